//! The learning curve: success rate and mean return (over the last 100 episodes) against
//! environment steps, as an SVG with two panels.

use crate::error::{TrainError, TrainResult};
use crate::trainer::UpdateMetrics;
use plotters::prelude::*;
use std::path::Path;

/// One curve: the value of a metric.
type Series = fn(&UpdateMetrics) -> f64;

/// Draws `metrics` to `path` (SVG).
pub fn write_learning_curve(
    path: &Path,
    title: &str,
    metrics: &[UpdateMetrics],
) -> TrainResult<()> {
    let err = |e: String| TrainError::Io {
        path: path.display().to_string(),
        message: e,
    };
    let root = SVGBackend::new(path, (900, 620)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let root = root
        .titled(title, ("sans-serif", 22))
        .map_err(|e| err(e.to_string()))?;
    let panels = root.split_evenly((2, 1));
    let steps = metrics.last().map_or(1, |m| m.env_steps.max(1)) as f64;
    let series: [(&str, Series); 2] = [
        ("success rate (last 100 episodes)", |m| {
            m.success_rate as f64
        }),
        ("mean return (last 100 episodes)", |m| m.mean_return as f64),
    ];
    for (panel, (label, f)) in panels.iter().zip(series) {
        let ys: Vec<f64> = metrics.iter().map(f).collect();
        let lo = ys.iter().copied().fold(0.0f64, f64::min);
        let hi = ys.iter().copied().fold(f64::MIN, f64::max).max(lo + 1e-3);
        let hi = if label.starts_with("success") {
            hi.max(1.0)
        } else {
            hi
        };
        let mut chart = ChartBuilder::on(panel)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(0f64..steps, lo..hi * 1.05)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("environment steps")
            .y_desc(label)
            .draw()
            .map_err(|e| err(e.to_string()))?;
        chart
            .draw_series(LineSeries::new(
                metrics.iter().map(|m| (m.env_steps as f64, f(m))),
                &BLUE,
            ))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}

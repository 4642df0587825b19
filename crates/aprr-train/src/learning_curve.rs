//! The learning curve: success rate and mean return (over the last 100 episodes) against
//! environment steps, as an SVG with two panels; for a STOP-head run (whose policy never STOPs)
//! the head's held-out precision and recall and its loss instead.

use crate::error::{TrainError, TrainResult};
use crate::trainer::UpdateMetrics;
use plotters::prelude::*;
use std::path::Path;

/// One curve: the value of a metric (NaN: none at that update).
type Series = fn(&UpdateMetrics) -> f64;

/// Updates averaged in a STOP-head curve (its per-update scores are noisy).
const STOP_WINDOW: usize = 10;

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
    let stop_head = metrics.iter().any(|m| m.phase == "stop-head");
    let series: [(&str, Series); 2] = if stop_head {
        [
            ("STOP head: held-out precision at 0.5 (10 updates)", |m| {
                m.stop_precision as f64
            }),
            ("STOP head: held-out recall at 0.5 (10 updates)", |m| {
                m.stop_recall as f64
            }),
        ]
    } else {
        [
            ("success rate (last 100 episodes)", |m| {
                m.success_rate as f64
            }),
            ("mean return (last 100 episodes)", |m| m.mean_return as f64),
        ]
    };
    let window = if stop_head { STOP_WINDOW } else { 1 };
    for (panel, (label, f)) in panels.iter().zip(series) {
        let ys = windowed(metrics, f, window);
        let lo = ys
            .iter()
            .copied()
            .filter(|y| y.is_finite())
            .fold(0.0f64, f64::min);
        let hi = ys
            .iter()
            .copied()
            .filter(|y| y.is_finite())
            .fold(f64::MIN, f64::max)
            .max(lo + 1e-3);
        let hi = if label.starts_with("success") || stop_head {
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
                metrics
                    .iter()
                    .zip(&ys)
                    .filter(|(_, y)| y.is_finite())
                    .map(|(m, &y)| (m.env_steps as f64, y)),
                &BLUE,
            ))
            .map_err(|e| err(e.to_string()))?;
    }
    root.present().map_err(|e| err(e.to_string()))
}

/// Per update, the mean of `f` over the last `window` updates' finite values (NaN when none).
fn windowed(metrics: &[UpdateMetrics], f: Series, window: usize) -> Vec<f64> {
    (0..metrics.len())
        .map(|i| {
            let values: Vec<f64> = metrics[(i + 1).saturating_sub(window)..=i]
                .iter()
                .map(f)
                .filter(|y| y.is_finite())
                .collect();
            values.iter().sum::<f64>() / values.len() as f64
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windowed_means_skip_missing_values() {
        let metric = |p: f32| UpdateMetrics {
            stop_precision: p,
            ..UpdateMetrics::default()
        };
        let ms = [metric(1.0), metric(f32::NAN), metric(0.5)];
        let ys = windowed(&ms, |m| m.stop_precision as f64, 2);
        assert_eq!(ys[0], 1.0);
        assert_eq!(ys[1], 1.0);
        assert_eq!(ys[2], 0.5);
        assert!(windowed(&ms[1..2], |m| m.stop_precision as f64, 2)[0].is_nan());
    }
}

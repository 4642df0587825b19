//! The learning curve: success rate and mean return (over the last 100 episodes) against
//! environment steps, two panels, as SVG or PNG (by the file's extension, `aprr-plot`); for a
//! STOP-head run (whose policy never STOPs) the head's held-out precision and recall instead.
//! The training phases (cloning, PPO, STOP head, APRR's Decision Net) are shaded and named;
//! a stage-2 run shows lambda's mean beside the success rate.

use crate::error::{TrainError, TrainResult};
use crate::update_metrics::UpdateMetrics;
use aprr_plot::plotters::coord::Shift;
use aprr_plot::plotters::prelude::*;
use aprr_plot::{FONT, Figure, write_figure};
use std::path::Path;

/// One curve: the value of a metric (NaN: none at that update).
type Series = fn(&UpdateMetrics) -> f64;

/// Updates averaged in a STOP-head curve (its per-update scores are noisy).
const STOP_WINDOW: usize = 10;

/// Picture size (pixels).
const SIZE: (u32, u32) = (900, 620);
/// Width of one character of a phase name (12 px font), pixels: an estimate, generous.
const LABEL_CHAR_PX: f64 = 7.0;

/// A run's learning curves.
struct LearningCurve<'a> {
    title: &'a str,
    metrics: &'a [UpdateMetrics],
}

impl Figure for LearningCurve<'_> {
    fn size(&self) -> (u32, u32) {
        SIZE
    }
    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        draw(root, self.title, self.metrics)
    }
}

/// Draws `metrics` to `path`: a PNG when it ends in `.png`, else an SVG.
pub fn write_learning_curve(
    path: &Path,
    title: &str,
    metrics: &[UpdateMetrics],
) -> TrainResult<()> {
    write_figure(path, &LearningCurve { title, metrics }).map_err(|e| TrainError::Io {
        path: e.path,
        message: e.message,
    })
}

/// Writes `learning_curve.svg` and `learning_curve.png` of `metrics` in the run directory
/// `out`.
pub fn write_learning_curves(
    out: &Path,
    title: &str,
    metrics: &[UpdateMetrics],
) -> TrainResult<()> {
    for file in ["learning_curve.svg", "learning_curve.png"] {
        write_learning_curve(&out.join(file), title, metrics)?;
    }
    Ok(())
}

/// The two panels of `metrics` on `root`.
fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    metrics: &[UpdateMetrics],
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let root = root.titled(title, (FONT, 22)).map_err(e)?;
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
    } else if metrics.iter().any(|m| m.phase.starts_with("decision")) {
        [
            ("success rate (last 100 episodes)", |m| {
                m.success_rate as f64
            }),
            ("lambda, mean over the rollout", |m| m.lambda_mean as f64),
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
        let finite = || ys.iter().copied().filter(|y| y.is_finite());
        let lo = finite().fold(0.0f64, f64::min);
        let hi = finite().fold(f64::MIN, f64::max).max(lo + 1e-3);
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
            .map_err(e)?;
        chart
            .configure_mesh()
            .x_desc("environment steps")
            .y_desc(label)
            .label_style((FONT, 12))
            .draw()
            .map_err(e)?;
        let spans = phase_spans(metrics);
        for &(phase, x0, x1) in &spans {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x0, lo), (x1, hi * 1.05)],
                    phase_colour(phase).filled(),
                )))
                .map_err(e)?;
        }
        // Names after all bands, so no band covers one; a name that would run into the one
        // before it goes a line lower.
        let width_px = chart.plotting_area().dim_in_pixel().0.max(1) as f64;
        let text_width = |name: &str| name.len() as f64 * LABEL_CHAR_PX * steps / width_px;
        let starts: Vec<f64> = spans.iter().map(|&(_, x0, _)| x0).collect();
        let line_height = (hi * 1.05 - lo) * 0.08;
        for (&(phase, x0, _), line) in spans
            .iter()
            .zip(label_lines(&starts, |i| text_width(phase_name(spans[i].0))))
        {
            chart
                .draw_series(std::iter::once(Text::new(
                    phase_name(phase).to_string(),
                    (x0 + steps * 0.005, hi * 1.02 - line as f64 * line_height),
                    (FONT, 12).into_font(),
                )))
                .map_err(e)?;
        }
        // One line per run of updates with a value: no line across a gap.
        let points: Vec<(f64, f64)> = metrics
            .iter()
            .zip(&ys)
            .map(|(m, &y)| (m.env_steps as f64, y))
            .collect();
        for run in points.split(|(_, y)| !y.is_finite()) {
            chart
                .draw_series(LineSeries::new(run.iter().copied(), &BLUE))
                .map_err(e)?;
        }
    }
    root.present().map_err(e)
}

/// The runs of updates of one phase: (phase, first env step, last env step), the first from 0.
fn phase_spans(metrics: &[UpdateMetrics]) -> Vec<(&str, f64, f64)> {
    let mut spans: Vec<(&str, f64, f64)> = Vec::new();
    let mut from = 0.0;
    for m in metrics {
        let x = m.env_steps as f64;
        match spans.last_mut() {
            Some(last) if last.0 == m.phase => last.2 = x,
            _ => spans.push((m.phase.as_str(), from, x)),
        }
        from = x;
    }
    spans
}

/// The line (0 = top) of each label starting at `starts[i]` (ascending) and `width(i)` wide:
/// the first line whose previous label ends before it starts.
fn label_lines(starts: &[f64], width: impl Fn(usize) -> f64) -> Vec<usize> {
    let mut ends: Vec<f64> = Vec::new();
    starts
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let line = ends.iter().position(|&end| end <= x).unwrap_or(ends.len());
            if line == ends.len() {
                ends.push(0.0);
            }
            ends[line] = x + width(i);
            line
        })
        .collect()
}

/// The light colour a phase is shaded with.
fn phase_colour(phase: &str) -> RGBColor {
    match phase {
        "bc" | "decision-critic" | "critic-warmup" => RGBColor(255, 236, 210),
        "ppo" | "decision" => RGBColor(222, 235, 255),
        _ => RGBColor(226, 246, 226),
    }
}

/// A phase's name on the picture.
fn phase_name(phase: &str) -> &str {
    match phase {
        "bc" => "cloning (the expert drives a falling share)",
        "ppo" => "PPO",
        "stop-head" => "STOP head",
        "decision-critic" => "Decision Net's critic alone",
        "critic-warmup" => "critic alone (actor frozen)",
        "decision" => "Decision Net (PPO on lambda)",
        other => other,
    }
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

    #[test]
    fn a_label_that_would_overlap_the_one_before_goes_a_line_lower() {
        // Labels 30 wide from 0, 10 (overlaps the first), 40 (after the first: its line), and
        // 45 (the first line is taken again up to 70, the second ends at 40).
        let lines = label_lines(&[0.0, 10.0, 40.0, 45.0], |_| 30.0);
        assert_eq!(lines, [0, 1, 0, 1]);
    }

    #[test]
    fn phases_are_spans_of_consecutive_updates() {
        let m = |steps: u64, phase: &str| UpdateMetrics {
            env_steps: steps,
            phase: phase.into(),
            ..UpdateMetrics::default()
        };
        let ms = [m(10, "bc"), m(20, "bc"), m(30, "ppo"), m(40, "ppo")];
        assert_eq!(
            phase_spans(&ms),
            vec![("bc", 0.0, 20.0), ("ppo", 20.0, 40.0)]
        );
        assert!(phase_spans(&[]).is_empty());
    }

    #[test]
    fn the_png_and_the_svg_are_written() {
        let dir_scratch = tempfile::tempdir().unwrap();
        let dir = dir_scratch.path().join("aprr_curve");
        std::fs::create_dir_all(&dir).unwrap();
        let ms: Vec<UpdateMetrics> = (1..=5)
            .map(|u| UpdateMetrics {
                update: u,
                env_steps: 100 * u,
                success_rate: u as f32 / 10.0,
                ..UpdateMetrics::default()
            })
            .collect();
        // The SVG first: it must not depend on the PNG having loaded the font.
        for name in ["c.svg", "c.png"] {
            write_learning_curve(&dir.join(name), "test", &ms).unwrap();
        }
        let png = image::open(dir.join("c.png")).unwrap().to_rgb8();
        assert_eq!(png.dimensions(), SIZE);
        // Text and the curve leave dark pixels on the white picture.
        let dark = png
            .pixels()
            .filter(|p| p.0.iter().all(|&c| c < 100))
            .count();
        assert!(dark > 1000, "{dark} dark pixels");
        let svg = std::fs::read_to_string(dir.join("c.svg")).unwrap();
        assert!(svg.contains("success rate"));
    }
}

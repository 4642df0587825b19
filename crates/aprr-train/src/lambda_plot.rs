//! Where the Decision Net trusts the learned policy: lambda against the visit frequency F and the
//! path density D at the agent's cell over a stage-2 rollout's steps, two scatter panels, as PNG
//! or SVG (`aprr-plot`). A stage-2 run writes `lambda_fd.png` at each checkpoint.

use crate::error::{TrainError, TrainResult};
use aprr_plot::plotters::coord::Shift;
use aprr_plot::plotters::prelude::*;
use aprr_plot::{FONT, Figure, write_figure};
use std::path::Path;

/// One step: `ln(1 + F) / 5` and D's share at the agent's cell, and lambda.
pub type LambdaPoint = (f32, f32, f32);

/// A panel's x axis: its label and the coordinate it reads.
type Axis = (&'static str, fn(&LambdaPoint) -> f32);

struct LambdaFigure<'a> {
    title: &'a str,
    points: &'a [LambdaPoint],
}

impl Figure for LambdaFigure<'_> {
    fn size(&self) -> (u32, u32) {
        (900, 420)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
        root.fill(&WHITE).map_err(e)?;
        let root = root.titled(self.title, (FONT, 20)).map_err(e)?;
        let panels = root.split_evenly((1, 2));
        let axes: [Axis; 2] = [
            ("F at the agent's cell: ln(1 + visits) / 5", |p| p.0),
            ("D at the agent's cell: share of its window visited", |p| {
                p.1
            }),
        ];
        for (panel, (label, x)) in panels.iter().zip(axes) {
            let hi = self.points.iter().map(x).fold(0.0f32, f32::max).max(1e-3) * 1.05;
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(48)
                .build_cartesian_2d(0f32..hi, 0f32..1f32)
                .map_err(e)?;
            chart
                .configure_mesh()
                .x_desc(label)
                .y_desc("lambda (1: the learned policy)")
                .label_style((FONT, 12))
                .draw()
                .map_err(e)?;
            chart
                .draw_series(
                    self.points
                        .iter()
                        .map(|p| Circle::new((x(p), p.2), 2, BLUE.mix(0.3).filled())),
                )
                .map_err(e)?;
        }
        root.present().map_err(e)
    }
}

/// Draws `points` to `path` (PNG by the extension, else SVG).
pub fn write_lambda_plot(path: &Path, title: &str, points: &[LambdaPoint]) -> TrainResult<()> {
    write_figure(path, &LambdaFigure { title, points }).map_err(|e| TrainError::Io {
        path: e.path,
        message: e.message,
    })
}

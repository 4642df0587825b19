//! The picture of `aprr calibrate-detector --plot FILE`: precision and recall of the goal
//! category against the threshold (overall, and recall by distance band), and the false
//! positives per frame against the threshold (all, false goals, background spots).

use aprr_plot::plotters::coord::Shift;
use aprr_plot::plotters::prelude::*;
use aprr_plot::{FONT, Figure, drawing_error};
use aprr_sim_perception::Calibration;

/// The calibration's two panels.
pub struct CalibrationPlot<'a> {
    /// The curves.
    pub calibration: &'a Calibration,
    /// The title.
    pub title: String,
}

type Curve<'a> = (String, Vec<(f64, f64)>, RGBColor);

impl CalibrationPlot<'_> {
    fn rates(&self) -> [Vec<Curve<'_>>; 2] {
        let c = self.calibration;
        let line = |f: &dyn Fn(&aprr_sim_perception::ThresholdRow) -> f32| -> Vec<(f64, f64)> {
            c.thresholds
                .iter()
                .map(|r| (r.threshold as f64, f(r) as f64))
                .collect()
        };
        let band_colours = [
            RGBColor(120, 170, 230),
            RGBColor(90, 130, 200),
            RGBColor(60, 90, 160),
            RGBColor(30, 50, 110),
        ];
        let mut lo = 0.0;
        let mut left: Vec<Curve> = vec![
            (
                "precision".into(),
                line(&|r| r.precision),
                RGBColor(200, 40, 40),
            ),
            ("recall".into(), line(&|r| r.recall), RGBColor(20, 20, 20)),
        ];
        for (b, &hi) in c.distance_bands.iter().enumerate() {
            let name = if hi.is_finite() {
                format!("recall {lo}-{hi} m")
            } else {
                format!("recall > {lo} m")
            };
            left.push((
                name,
                line(&|r| r.recall_by_distance[b]),
                band_colours[b % 4],
            ));
            lo = hi;
        }
        let right: Vec<Curve> = vec![
            (
                "false positives (any category)".into(),
                line(&|r| r.false_positives_per_frame),
                RGBColor(20, 20, 20),
            ),
            (
                "false goal detections".into(),
                line(&|r| r.false_targets_per_frame),
                RGBColor(200, 40, 40),
            ),
            (
                "... from background spots".into(),
                line(&|r| r.background_false_targets_per_frame),
                RGBColor(230, 140, 30),
            ),
            (
                "... from look-alikes".into(),
                line(&|r| r.look_alike_false_targets_per_frame),
                RGBColor(40, 150, 60),
            ),
        ];
        [left, right]
    }
}

impl Figure for CalibrationPlot<'_> {
    fn size(&self) -> (u32, u32) {
        (1100, 480)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(drawing_error)?;
        let root = root
            .titled(&self.title, (FONT, 18))
            .map_err(drawing_error)?;
        let panels = root.split_evenly((1, 2));
        let [left, right] = self.rates();
        let top = right
            .iter()
            .flat_map(|c| c.1.iter().map(|p| p.1))
            .fold(0.05, f64::max);
        let axes = [
            (
                "precision, recall (goal category)",
                left,
                1.0,
                SeriesLabelPosition::LowerLeft,
            ),
            (
                "per frame",
                right,
                top * 1.05,
                SeriesLabelPosition::UpperRight,
            ),
        ];
        for (panel, (y_desc, curves, y_max, corner)) in panels.iter().zip(axes) {
            let mut chart = ChartBuilder::on(panel)
                .margin(12)
                .x_label_area_size(36)
                .y_label_area_size(50)
                .build_cartesian_2d(0.05f64..0.95, 0f64..y_max)
                .map_err(drawing_error)?;
            chart
                .configure_mesh()
                .x_desc("confidence threshold")
                .y_desc(y_desc)
                .label_style((FONT, 12))
                .draw()
                .map_err(drawing_error)?;
            for (name, points, colour) in curves {
                chart
                    .draw_series(LineSeries::new(points, colour.stroke_width(2)))
                    .map_err(drawing_error)?
                    .label(name)
                    .legend(move |(x, y)| {
                        PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .label_font((FONT, 12))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(corner)
                .draw()
                .map_err(drawing_error)?;
        }
        root.present().map_err(drawing_error)
    }
}

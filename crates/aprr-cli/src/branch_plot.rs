//! The picture of `aprr compare-drivers` (`branch_points.png`): per group of branch points (all,
//! by F, by the episode's progress) the share of points whose stretch won (a bar up) and lost (a
//! bar down), for one comparison or several side by side (the Category Net and the random-moves
//! control on the same points).

use aprr_eval::BranchGroup;
use aprr_plot::plotters::coord::Shift;
use aprr_plot::plotters::prelude::*;
use aprr_plot::{FONT, Figure, drawing_error};

/// Groups drawn (the first nine of `branch_groups`: all, F, progress).
const DRAWN: usize = 9;

/// Won and lost shares of several comparisons' groups.
pub struct BranchPlot {
    /// Per comparison: its legend name and its groups (the same groups in the same order).
    pub runs: Vec<(String, Vec<BranchGroup>)>,
    /// The title.
    pub title: String,
}

impl Figure for BranchPlot {
    fn size(&self) -> (u32, u32) {
        (1100, 520)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(drawing_error)?;
        let root = root
            .titled(&self.title, (FONT, 16))
            .map_err(drawing_error)?;
        let share = |k: usize, g: &BranchGroup| k as f64 / g.n.max(1) as f64;
        let top = self
            .runs
            .iter()
            .flat_map(|(_, gs)| gs.iter().take(DRAWN))
            .map(|g| share(g.won, g).max(share(g.lost, g)))
            .fold(0.05, f64::max)
            * 1.15;
        let names: Vec<String> = self.runs[0]
            .1
            .iter()
            .take(DRAWN)
            .map(|g| format!("{} ({})", g.name, g.n))
            .collect();
        let mut chart = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(-0.5f64..(DRAWN as f64 - 0.5), -top..top)
            .map_err(drawing_error)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(DRAWN)
            .x_label_formatter(&|x| {
                let k = x.round();
                match names.get(k as usize) {
                    Some(n) if (x - k).abs() < 1e-6 => n.clone(),
                    _ => String::new(),
                }
            })
            .y_desc("share of points: won (up), lost (down)")
            .y_label_formatter(&|y| format!("{:.2}", y.abs()))
            .label_style((FONT, 11))
            .draw()
            .map_err(drawing_error)?;
        let palette = [
            (RGBColor(40, 120, 200), RGBColor(200, 60, 40)),
            (RGBColor(150, 190, 230), RGBColor(235, 160, 140)),
            (RGBColor(90, 90, 90), RGBColor(170, 170, 170)),
        ];
        let width = 0.8 / self.runs.len() as f64;
        for (r, (name, groups)) in self.runs.iter().enumerate() {
            let (up, down) = palette[r % palette.len()];
            let left = |k: usize| k as f64 - 0.4 + r as f64 * width;
            let bars = |f: &dyn Fn(&BranchGroup) -> f64, colour: RGBColor| -> Vec<_> {
                let (groups, left) = (&groups, &left);
                groups
                    .iter()
                    .take(DRAWN)
                    .enumerate()
                    .map(|(k, g)| {
                        let (x0, x1) = (left(k) + 0.02, left(k) + width - 0.02);
                        Rectangle::new([(x0, 0.0), (x1, f(g))], colour.filled())
                    })
                    .collect()
            };
            chart
                .draw_series(bars(&|g| share(g.won, g), up))
                .map_err(drawing_error)?
                .label(format!("{name}: won"))
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], up.filled()));
            chart
                .draw_series(bars(&|g| -share(g.lost, g), down))
                .map_err(drawing_error)?
                .label(format!("{name}: lost"))
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 14, y + 5)], down.filled()));
        }
        chart
            .draw_series(LineSeries::new(
                [(-0.5, 0.0), (DRAWN as f64 - 0.5, 0.0)],
                BLACK.stroke_width(1),
            ))
            .map_err(drawing_error)?;
        chart
            .configure_series_labels()
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperRight)
            .draw()
            .map_err(drawing_error)?;
        root.present().map_err(drawing_error)
    }
}

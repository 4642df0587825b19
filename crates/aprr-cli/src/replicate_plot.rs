//! The picture of `aprr compare A B1 .. BR --plot FILE`: the episodes counted by how many of B's
//! R replicates succeed on them (0 to R), one bar for the episodes A fails and one for those A
//! solves. Where a deterministic A and a sampling B part is then plain to see: the episodes A
//! fails that B solves in some of its replicates, and the reverse.

use aprr_plot::plotters::coord::Shift;
use aprr_plot::plotters::prelude::*;
use aprr_plot::{FONT, Figure, drawing_error};

/// Episode counts by B's successes, split by A's outcome.
pub struct ReplicatePlot {
    /// `[k][a]`: episodes on which k replicates of B succeed and A fails (`a` 0) or succeeds (1).
    pub counts: Vec<[usize; 2]>,
    /// A's and B's names for the legend.
    pub names: (String, String),
}

impl ReplicatePlot {
    /// From A's successes and, per episode, B's replicates' successes.
    pub fn new(a: &[bool], b: &[Vec<bool>], names: (String, String)) -> Self {
        let r = b.first().map_or(0, Vec::len);
        let mut counts = vec![[0usize; 2]; r + 1];
        for (&sa, sb) in a.iter().zip(b) {
            let k = sb.iter().filter(|&&s| s).count();
            counts[k][usize::from(sa)] += 1;
        }
        Self { counts, names }
    }
}

impl Figure for ReplicatePlot {
    fn size(&self) -> (u32, u32) {
        (760, 460)
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(drawing_error)?;
        let r = self.counts.len() - 1;
        let title =
            format!("episodes by the replicates of B that succeed (of {r}), by A's outcome");
        let root = root.titled(&title, (FONT, 15)).map_err(drawing_error)?;
        let top = self.counts.iter().flatten().copied().max().unwrap_or(1) as f64 * 1.15;
        let mut chart = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(-0.5f64..(r as f64 + 0.5), 0.0..top)
            .map_err(drawing_error)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(r + 1)
            .x_label_formatter(&|x| {
                let k = x.round();
                if (x - k).abs() < 1e-6 {
                    format!("{k}")
                } else {
                    String::new()
                }
            })
            .x_desc(format!("replicates of B that succeed ({})", self.names.1))
            .y_desc("episodes")
            .y_label_formatter(&|y| format!("{y:.0}"))
            .label_style((FONT, 11))
            .draw()
            .map_err(drawing_error)?;
        let series = [
            (0, RGBColor(200, 60, 40), format!("{} fails", self.names.0)),
            (
                1,
                RGBColor(40, 120, 200),
                format!("{} succeeds", self.names.0),
            ),
        ];
        for (a, colour, label) in series {
            let left = |k: usize| k as f64 - 0.4 + a as f64 * 0.4;
            let bars = self.counts.iter().enumerate().map(move |(k, c)| {
                Rectangle::new(
                    [(left(k) + 0.02, 0.0), (left(k) + 0.38, c[a] as f64)],
                    colour.filled(),
                )
            });
            chart
                .draw_series(bars)
                .map_err(drawing_error)?
                .label(label)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], colour.filled())
                });
        }
        chart
            .configure_series_labels()
            .label_font((FONT, 12))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperMiddle)
            .draw()
            .map_err(drawing_error)?;
        root.present().map_err(drawing_error)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-counted: A = (F, T, F, T), B's two replicates (T,T), (T,F), (F,F), (F,F): k = 2
    /// with A failing, k = 1 with A solving, k = 0 once each way.
    #[test]
    fn counts_by_successes_and_a_outcome() {
        let p = ReplicatePlot::new(
            &[false, true, false, true],
            &[
                vec![true, true],
                vec![true, false],
                vec![false, false],
                vec![false, false],
            ],
            ("A".into(), "B".into()),
        );
        assert_eq!(p.counts, vec![[1, 1], [0, 1], [1, 0]]);
    }
}

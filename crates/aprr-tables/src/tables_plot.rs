//! `tables.png`: SR per row with its 95% interval, ours beside the paper's, one panel per
//! perception mode.

use crate::tables::{Entry, Tables};
use aprr_plot::plotters::coord::Shift;
use aprr_plot::plotters::prelude::*;
use aprr_plot::{FONT, Figure, drawing_error};

/// The picture of [`Tables`].
pub struct TablesPlot<'a> {
    /// The tables.
    pub tables: &'a Tables,
}

const OURS: RGBColor = RGBColor(30, 90, 180);
const PAPER: RGBColor = RGBColor(200, 40, 40);
const ROW_PX: u32 = 26;

impl TablesPlot<'_> {
    fn rows(&self, mode: &str) -> Vec<&Entry> {
        self.tables
            .entries
            .iter()
            .filter(|e| e.perception == mode)
            .collect()
    }
}

fn label(e: &Entry) -> String {
    let name = if e.ours {
        format!("{} (ours)", e.name)
    } else {
        e.name.to_string()
    };
    if e.metrics.is_none() {
        format!("{name} [not run]")
    } else {
        name
    }
}

fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    rows: &[&Entry],
) -> Result<(), String> {
    let n = rows.len() as i32;
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 18))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(300)
        // Two empty segments above the rows hold the legend.
        .build_cartesian_2d(0f64..100f64, (0..n + 1).into_segmented())
        .map_err(drawing_error)?;
    chart
        .configure_mesh()
        .x_desc("SR (%)")
        .x_label_formatter(&|x| format!("{x:.0}"))
        .y_labels(rows.len() + 3)
        .y_label_formatter(&|v| match v {
            SegmentValue::CenterOf(i) => rows
                .get((n - 1 - *i) as usize)
                .map_or(String::new(), |e| label(e)),
            _ => String::new(),
        })
        .label_style((FONT, 13))
        .draw()
        .map_err(drawing_error)?;
    let y = |k: usize| SegmentValue::CenterOf(n - 1 - k as i32);
    for (k, e) in rows.iter().enumerate() {
        if let Some(m) = &e.metrics {
            let sr = m.sr;
            chart
                .draw_series([PathElement::new(
                    vec![(sr.low, y(k)), (sr.high, y(k))],
                    OURS.stroke_width(2),
                )])
                .map_err(drawing_error)?;
            chart
                .draw_series([Circle::new((sr.mean, y(k)), 4, OURS.filled())])
                .map_err(drawing_error)?;
        }
        if let Some(p) = e.paper {
            chart
                .draw_series([Cross::new(
                    (f64::from(p.sr), y(k)),
                    5,
                    PAPER.stroke_width(2),
                )])
                .map_err(drawing_error)?;
        }
    }
    // The legend: two empty series that only name the markers.
    chart
        .draw_series(std::iter::empty::<Circle<(f64, SegmentValue<i32>), i32>>())
        .map_err(drawing_error)?
        .label("ours, 95% interval")
        .legend(|(x, y)| Circle::new((x + 8, y), 4, OURS.filled()));
    chart
        .draw_series(std::iter::empty::<Cross<(f64, SegmentValue<i32>), i32>>())
        .map_err(drawing_error)?
        .label("paper")
        .legend(|(x, y)| Cross::new((x + 8, y), 5, PAPER.stroke_width(2)));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .label_font((FONT, 13))
        .draw()
        .map_err(drawing_error)
}

impl Figure for TablesPlot<'_> {
    fn size(&self) -> (u32, u32) {
        let n = self.rows("gt").len().max(self.rows("sim-detector").len()) as u32;
        (1500, 110 + ROW_PX * (n + 2))
    }

    fn draw<DB: DrawingBackend>(&self, root: DrawingArea<DB, Shift>) -> Result<(), String> {
        root.fill(&WHITE).map_err(drawing_error)?;
        let panels = root.split_evenly((1, 2));
        panel(
            &panels[0],
            "simulated detector (paper: its detector)",
            &self.rows("sim-detector"),
        )?;
        panel(&panels[1], "ground truth", &self.rows("gt"))?;
        root.present().map_err(drawing_error)
    }
}

//! The paper's Tables 1 and 2 from evaluation runs (issue 19): the rows and the paper's values
//! ([`ROWS`]), each row's metrics with 95% bootstrap intervals, its paired difference to Rule*
//! with an exact McNemar test, the paper's claims checked ([`CLAIMS`]), and `tables.md`,
//! `tables.json` and `tables.png`. The runs themselves are made by `aprr reproduce`, one
//! `aprr eval` per row and mode.

mod claims;
mod error;
mod markdown;
mod results_page;
mod row_metrics;
mod rows;
mod seed_spread;
mod tables;
mod tables_plot;

pub use claims::{CLAIMS, Claim, ClaimMetric, Verdict, verdict};
pub use error::{BEGIN, END, TablesError};
pub use markdown::markdown;
pub use results_page::{replace_section, update_results_page};
pub use row_metrics::RowMetrics;
pub use rows::{PaperValue, ROWS, Retrain, Row, row_by_key};
pub use seed_spread::{SeedRun, SeedSpread, seed_spreads};
pub use tables::{ClaimCheck, Entry, Paired, RowRun, Tables, paired};
pub use tables_plot::TablesPlot;

use std::path::Path;

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> TablesError + '_ {
    move |source| TablesError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Writes `tables.md`, `tables.json` and `tables.png` into `dir`.
pub fn write_tables(dir: &Path, tables: &Tables) -> Result<(), TablesError> {
    let md = dir.join("tables.md");
    std::fs::write(&md, markdown(tables)).map_err(io(&md))?;
    let json = dir.join("tables.json");
    let text = serde_json::to_string_pretty(tables).expect("the tables serialise");
    std::fs::write(&json, text + "\n").map_err(io(&json))?;
    aprr_plot::write_figure(&dir.join("tables.png"), &TablesPlot { tables })?;
    Ok(())
}

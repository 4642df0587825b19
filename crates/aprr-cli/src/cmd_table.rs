//! `aprr table`: one markdown table of several evaluation runs.

use anyhow::{Context, Result};
use aprr_eval::{Summary, markdown_table};
use clap::Parser;
use std::path::PathBuf;

/// Arguments of `aprr table`.
#[derive(Parser)]
pub struct Args {
    /// Run directories (each with a summary.json).
    #[arg(long, num_args = 1.., required = true)]
    runs: Vec<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let mut summaries = Vec::new();
    for dir in &a.runs {
        let path = dir.join("summary.json");
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("reading {}", path.display()))?;
        let s: Summary = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a run summary", path.display()))?;
        summaries.push(s);
    }
    print!("{}", markdown_table(&summaries));
    Ok(())
}

//! `aprr curve`: redraws a training run's learning curves (`learning_curve.svg` and `.png`) from
//! its `metrics.jsonl`, e.g. for a committed run under `models/runs/` that has no checkpoint.

use anyhow::{Context, Result};
use aprr_train::{read_metrics, write_learning_curves};
use clap::Parser;
use std::path::PathBuf;

/// Arguments of `aprr curve`.
#[derive(Parser)]
pub struct Args {
    /// Run directory holding `metrics.jsonl`; the curves are written beside it.
    #[arg(long)]
    run: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let metrics_path = a.run.join("metrics.jsonl");
    anyhow::ensure!(
        metrics_path.is_file(),
        "{} not found: --run must be a training run directory",
        metrics_path.display()
    );
    let metrics = read_metrics(&metrics_path, u64::MAX)?;
    let name = a
        .run
        .file_name()
        .map_or("run".to_string(), |n| n.to_string_lossy().into_owned());
    write_learning_curves(&a.run, &name, &metrics)
        .with_context(|| format!("drawing the curves of {}", a.run.display()))?;
    println!(
        "{} updates: wrote {}/learning_curve.svg and .png",
        metrics.len(),
        a.run.display()
    );
    Ok(())
}

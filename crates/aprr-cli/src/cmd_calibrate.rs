//! `aprr calibrate-detector`: the simulated detector's curves.

use crate::cmd_episodes::load_config;
use anyhow::Result;
use aprr_sim::{HomeLibrary, val_episodes};
use aprr_sim_perception::{SimDetectorConfig, calibrate};
use clap::Parser;
use std::path::PathBuf;

/// Arguments of `aprr calibrate-detector`.
#[derive(Parser)]
pub struct Args {
    /// Views to sample around val targets.
    #[arg(long, default_value_t = 2000)]
    frames: u32,
    /// Detector config (TOML); defaults are `configs/sim_detector.toml`'s.
    #[arg(long)]
    detector_config: Option<PathBuf>,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Seed of the sampled views and the detector.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(a.frames >= 1, "--frames must be at least 1");
    let detector = match &a.detector_config {
        Some(p) => SimDetectorConfig::from_toml_file(p)?,
        None => SimDetectorConfig::default(),
    };
    let library = HomeLibrary::new(load_config(&a.config)?);
    let episodes = val_episodes(&library)?;
    let c = calibrate(&library, &episodes, &detector, a.frames, a.seed)?;
    if a.json {
        println!("{}", serde_json::to_string(&c)?);
        return Ok(());
    }
    println!(
        "sim-detector over {} views around val targets (threshold {}):",
        c.frames, detector.threshold
    );
    println!("  target objects by visible pixels (at 160x120):");
    println!(
        "    {:>10} {:>7} {:>7} {:>9}",
        "< pixels", "count", "recall", "mean conf"
    );
    for b in &c.objects_by_pixels {
        println!(
            "    {:>10} {:>7} {:>7.3} {:>9.3}",
            b.upper, b.count, b.recall, b.mean_confidence
        );
    }
    println!("  all vocabulary instances by visible fraction:");
    println!(
        "    {:>10} {:>7} {:>7} {:>9}",
        "< fraction", "count", "recall", "mean conf"
    );
    for b in &c.all_by_visible_fraction {
        println!(
            "    {:>10.2} {:>7} {:>7.3} {:>9.3}",
            b.upper.min(1.0),
            b.count,
            b.recall,
            b.mean_confidence
        );
    }
    println!(
        "  false positives per frame: {:.3} (configured {})",
        c.false_positives_per_frame, detector.false_positives_per_frame
    );
    println!(
        "  target from its best viewpoint: recall {:.3}, mean conf {:.3}",
        c.best_viewpoint_recall, c.best_viewpoint_confidence
    );
    println!(
        "  target from 2.5-4 m:            recall {:.3}, mean conf {:.3}",
        c.far_recall, c.far_confidence
    );
    Ok(())
}

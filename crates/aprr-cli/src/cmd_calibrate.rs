//! `aprr calibrate-detector`: the simulated detector's curves.

use crate::calibration_plot::CalibrationPlot;
use crate::cmd_episodes::{load_config, split_episodes};
use anyhow::Result;
use aprr_sim::HomeLibrary;
use aprr_sim_perception::{
    Calibration, MIN_TARGET_PIXELS, SIM_DETECTOR_VERSION, SimDetectorConfig, calibrate,
};
use aprr_types::Split;
use clap::Parser;
use std::path::PathBuf;

/// Arguments of `aprr calibrate-detector`.
#[derive(Parser)]
pub struct Args {
    /// Samples (each a view around a goal candidate and a view from anywhere in its home).
    #[arg(long, default_value_t = 2000)]
    frames: u32,
    /// Homes to sample: `train` (where the defaults were tuned) or `val`.
    #[arg(long, value_enum, default_value_t = Split::Train)]
    split: Split,
    /// Detector config (TOML); defaults are `configs/sim_detector.toml`'s.
    #[arg(long)]
    detector_config: Option<PathBuf>,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Seed of the sampled views, the train episodes and the detector's per-frame stream.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Also draw the curves against the threshold (PNG or SVG, by the extension).
    #[arg(long)]
    plot: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(a.frames >= 1, "--frames must be at least 1");
    let detector = match &a.detector_config {
        Some(p) => SimDetectorConfig::from_toml_file(p)?,
        None => SimDetectorConfig::default(),
    };
    let library = HomeLibrary::new(load_config(&a.config)?);
    let episodes = split_episodes(&library, a.split, 400, a.seed)?;
    let c = calibrate(&library, &episodes, &detector, a.frames, a.seed)?;
    if let Some(path) = &a.plot {
        let title = format!(
            "sim-detector v{SIM_DETECTOR_VERSION}: {} samples of {} homes",
            c.frames,
            a.split.name()
        );
        aprr_plot::write_figure(
            path,
            &CalibrationPlot {
                calibration: &c,
                title,
            },
        )?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&c)?);
        return Ok(());
    }
    print_report(&c, &detector, a.split);
    Ok(())
}

fn band_names(c: &Calibration) -> Vec<String> {
    let mut lo = 0.0;
    c.distance_bands
        .iter()
        .map(|&hi| {
            let name = if hi.is_finite() {
                format!("{lo}-{hi} m")
            } else {
                format!(">{lo} m")
            };
            lo = hi;
            name
        })
        .collect()
}

fn print_report(c: &Calibration, detector: &SimDetectorConfig, split: Split) {
    println!(
        "sim-detector (model version {SIM_DETECTOR_VERSION}) over {} samples of {} homes (configured threshold {}):",
        c.frames,
        split.name(),
        detector.threshold
    );
    println!(
        "  goal category against the threshold (recall of goal instances with >= {MIN_TARGET_PIXELS} px):"
    );
    println!(
        "    {:>5} {:>9} {:>7} {:>10} {:>13} {:>11} {:>11}",
        "thr", "precision", "recall", "FP/frame", "false goal/fr", "background", "look-alike"
    );
    for r in &c.thresholds {
        println!(
            "    {:>5.1} {:>9.3} {:>7.3} {:>10.3} {:>13.3} {:>11.3} {:>11.3}",
            r.threshold,
            r.precision,
            r.recall,
            r.false_positives_per_frame,
            r.false_targets_per_frame,
            r.background_false_targets_per_frame,
            r.look_alike_false_targets_per_frame
        );
    }
    let bands = band_names(c);
    println!("  by distance band (precision / recall):");
    print!("    {:>5}", "thr");
    for b in &bands {
        print!(" {b:>15}");
    }
    println!();
    for r in &c.thresholds {
        print!("    {:>5.1}", r.threshold);
        for (p, rc) in r.precision_by_distance.iter().zip(&r.recall_by_distance) {
            print!("   {p:>5.3} / {rc:>5.3}");
        }
        println!();
    }
    let k = &c.correlation;
    println!(
        "  frame-to-frame correlation of the goal instance's confidence (error = confidence - model quality):"
    );
    println!(
        "    one step apart ({} pairs): confidence {:.3}, error {:.3}",
        k.nearby_pairs, k.nearby_confidence, k.nearby_error
    );
    println!(
        "    90-180 deg apart ({} pairs): confidence {:.3}, error {:.3}",
        k.far_pairs, k.far_confidence, k.far_error
    );
    println!("  goal objects by visible pixels (at 160x120), at the configured threshold:");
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
        "  target from its best viewpoint: recall {:.3}, mean conf {:.3}",
        c.best_viewpoint_recall, c.best_viewpoint_confidence
    );
    println!(
        "  target from 2.5-4 m:            recall {:.3}, mean conf {:.3}",
        c.far_recall, c.far_confidence
    );
}

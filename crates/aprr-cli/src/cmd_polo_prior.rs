//! `aprr polo-prior`: counts PoLo's object-location prior on the 38 train homes and writes it
//! (the shipped `models/polo_prior.json`), with the most telling receptacles of one goal.

use crate::cmd_episodes::load_config;
use anyhow::{Context, Result};
use aprr_sim::HomeLibrary;
use aprr_types::{Goal, ObjectCategory, ReceptacleCategory};
use clap::Parser;
use std::path::PathBuf;

/// Arguments of `aprr polo-prior`.
#[derive(Parser)]
pub struct Args {
    /// Output file.
    #[arg(long, default_value = "models/polo_prior.json")]
    out: PathBuf,
    /// A candidate is near a receptacle within this distance of its footprint, metres.
    #[arg(long, default_value_t = 3.0)]
    radius_m: f32,
    /// Pseudo-counts with which a goal object's own counts lean on its start receptacle's.
    #[arg(long, default_value_t = 5.0)]
    backoff_weight: f32,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(
        a.radius_m.is_finite() && (0.1..=20.0).contains(&a.radius_m),
        "--radius-m {}: expected 0.1..=20",
        a.radius_m
    );
    anyhow::ensure!(
        a.backoff_weight.is_finite() && (0.0..=1000.0).contains(&a.backoff_weight),
        "--backoff-weight {}: expected 0..=1000",
        a.backoff_weight
    );
    let library = HomeLibrary::new(load_config(&a.config)?);
    let prior = aprr_train::count_polo_prior(&library, a.radius_m, a.backoff_weight)?;
    let text = serde_json::to_string(&prior)? + "\n";
    std::fs::write(&a.out, text).with_context(|| format!("writing {}", a.out.display()))?;
    println!(
        "wrote {} ({}; {} object entries)",
        a.out.display(),
        prior.source,
        prior.object_entries.len()
    );
    let (cup, table) = (
        ObjectCategory::from_name("cup"),
        ReceptacleCategory::from_name("table"),
    );
    if let (Some(object), Some(start)) = (cup, table) {
        let goal = Goal {
            object,
            start_receptacle: start,
            goal_receptacle: start,
        };
        let g = prior.for_goal(&goal);
        let mut near: Vec<(f32, &str)> = ReceptacleCategory::all()
            .map(|c| (g.near[c.index()], c.name()))
            .collect();
        near.sort_by(|x, y| y.0.total_cmp(&x.0));
        let top: Vec<String> = near[..5]
            .iter()
            .map(|(p, n)| format!("{n} {p:.2}"))
            .collect();
        println!(
            "cup on table: a candidate within {} m of any receptacle {:.2}; of a {}",
            a.radius_m,
            g.base,
            top.join(", ")
        );
    }
    Ok(())
}

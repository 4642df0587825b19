//! `aprr compare-drivers`: APRR's two drivers from the same states (ours, issue 18): along
//! Rule*'s own episodes, at every `--every`-th step a copy of the episode is driven by the
//! Category Net for `--hold` steps and then by the Rule Model again; which stretches turn the
//! episode's outcome, where (F, progress, disagreement), and what the checkpoint's Decision Net
//! says there. For train episodes: whatever learns from it must not see val.

use crate::cmd_episodes::split_episodes;
use anyhow::{Context, Result};
use aprr_agent::RuleConfig;
use aprr_eval::{ComparisonConfig, EvalError, PerceptionConfig, compare_drivers, summary_table};
use aprr_perception::PerceptionMode;
use aprr_policy::{ActionSelection, AprrAgent, LambdaMode};
use aprr_sim::{HomeLibrary, SimConfig};
use aprr_types::Split;
use clap::Parser;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Arguments of `aprr compare-drivers`.
#[derive(Parser)]
pub struct Args {
    /// A stage-2 checkpoint (default: the shipped models/aprr_explore.safetensors), or any
    /// policy checkpoint (then no lambda is reported).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// Train episodes (sampled from seed 0) to run.
    #[arg(long, default_value_t = 100)]
    episodes: u64,
    /// Skip the first K of them (to extend a comparison with new episodes).
    #[arg(long, default_value_t = 0)]
    skip: u64,
    /// Branch at every N-th step of Rule*'s episode.
    #[arg(long, default_value_t = 50)]
    every: u32,
    /// Steps the Category Net drives a branch before the Rule Model takes over again.
    #[arg(long, default_value_t = 16)]
    hold: u32,
    /// How the Category Net chooses in its stretch: `sample` or `greedy`.
    #[arg(long, default_value = "sample")]
    rl_actions: String,
    /// Who drives the stretch: `category-net` (APRR's policy) or `random-moves` (the control:
    /// uniform moves, never STOP).
    #[arg(long, default_value = "category-net")]
    driver: String,
    /// Perception.
    #[arg(long, value_enum, default_value = "gt")]
    perception: PerceptionMode,
    /// Worker threads (at most the machine's cores; the results do not depend on them).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Output directory (branch_points.jsonl, summary.md).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    let threads = crate::threads::capped(a.threads)?;
    anyhow::ensure!(a.episodes >= 1, "--episodes must be at least 1");
    let checkpoint = match &a.checkpoint {
        Some(p) => p.clone(),
        None => crate::shipped::shipped_file("models/aprr_explore.safetensors")?,
    };
    let config = ComparisonConfig {
        every: a.every,
        hold: a.hold,
        selection: a.rl_actions.parse().map_err(anyhow::Error::msg)?,
        perception: PerceptionConfig::of_mode(a.perception),
        driver: a.driver.parse().map_err(anyhow::Error::msg)?,
        threads,
    };
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create {}", a.out.display()))?;
    let sim = SimConfig::default();
    let library = Arc::new(HomeLibrary::new(sim));
    let all = split_episodes(&library, Split::Train, a.skip + a.episodes, 0)?;
    let episodes = &all[a.skip as usize..];
    let make = || {
        AprrAgent::from_checkpoint(
            &checkpoint,
            RuleConfig::default(),
            LambdaMode::Fixed(0.0),
            ActionSelection::Greedy,
        )
        .map_err(EvalError::from)
    };
    let started = Instant::now();
    let points = compare_drivers(&config, library, episodes, &make)?;
    let path = a.out.join("branch_points.jsonl");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
    for p in &points {
        writeln!(f, "{}", serde_json::to_string(p)?)?;
    }
    f.flush()?;
    let table = summary_table(&points);
    let header = format!(
        "Driver comparison: {} train episodes from {}, a branch every {} steps, its first {} \
         steps driven by {} ({}), {:?} perception, {} ({:.0} s)\n\n",
        episodes.len(),
        a.skip,
        a.every,
        a.hold,
        a.driver,
        a.rl_actions,
        a.perception,
        checkpoint.display(),
        started.elapsed().as_secs_f64()
    );
    std::fs::write(a.out.join("summary.md"), format!("{header}{table}"))?;
    let about = serde_json::json!({
        "checkpoint": checkpoint.display().to_string(),
        "split": "train", "episodes": a.episodes, "skip": a.skip,
        "every": a.every, "hold": a.hold, "driver": a.driver, "rl_actions": a.rl_actions,
        "perception": format!("{:?}", a.perception), "points": points.len(),
        "wall_s": started.elapsed().as_secs_f64(), "binary": crate::binary_id(),
    });
    std::fs::write(
        a.out.join("comparison.json"),
        serde_json::to_string_pretty(&about)?,
    )?;
    print!("{header}{table}");
    println!("wrote {}, summary.md and comparison.json", path.display());
    Ok(())
}

//! `aprr compare-drivers`: APRR's two drivers from the same states (ours, issue 18): along
//! Rule*'s own episodes, at every `--every`-th step a copy of the episode is driven by the
//! Category Net for `--hold` steps and then by the Rule Model again; which stretches turn the
//! episode's outcome, where (F, progress, disagreement), and what the checkpoint's Decision Net
//! says there. For train episodes: whatever learns from it must not see val.

use crate::branch_plot::BranchPlot;
use crate::cmd_episodes::split_episodes;
use anyhow::{Context, Result};
use aprr_agent::RuleConfig;
use aprr_eval::{
    BranchPoint, ComparisonConfig, EvalError, PerceptionConfig, branch_groups, compare_drivers,
    read_branch_points, summary_table, write_branch_points,
};
use aprr_perception::PerceptionMode;
use aprr_policy::{ActionSelection, AprrAgent, LambdaMode};
use aprr_sim::{HomeLibrary, SimConfig};
use aprr_types::Split;
use clap::Parser;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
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
    /// Output directory (branch_points.jsonl, summary.md, comparison.json, branch_points.png).
    #[arg(long)]
    out: PathBuf,
    /// Run nothing: redraw branch_points.png (and print the table) from --out's
    /// branch_points.jsonl.
    #[arg(long)]
    redraw: bool,
    /// Other comparisons' output directories (e.g. the random-moves control) drawn beside this
    /// one in branch_points.png, every one on the branch points all of them share.
    #[arg(long, num_args = 1..)]
    beside: Vec<PathBuf>,
}

pub fn run(a: Args) -> Result<()> {
    let path = a.out.join("branch_points.jsonl");
    let points = if a.redraw {
        read_branch_points(&path)?
    } else {
        let points = compare(&a)?;
        write_branch_points(&path, &points)?;
        points
    };
    let mut runs = vec![(run_name(&a.out), points)];
    for dir in &a.beside {
        runs.push((
            run_name(dir),
            read_branch_points(&dir.join("branch_points.jsonl"))?,
        ));
    }
    let png = a.out.join("branch_points.png");
    draw(&png, runs)?;
    match a.redraw {
        true => println!("wrote {}", png.display()),
        false => println!(
            "wrote {}, summary.md, comparison.json and branch_points.png",
            path.display()
        ),
    }
    Ok(())
}

/// The comparison the arguments ask for: run, summed up in summary.md and comparison.json.
fn compare(a: &Args) -> Result<Vec<BranchPoint>> {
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
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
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
    let wall_s = started.elapsed().as_secs_f64();
    let header = format!(
        "Driver comparison: {} train episodes from {}, a branch every {} steps, its first {} \
         steps driven by {} ({}), {:?} perception, {} ({wall_s:.0} s)\n\n",
        episodes.len(),
        a.skip,
        a.every,
        a.hold,
        a.driver,
        a.rl_actions,
        a.perception,
        checkpoint.display(),
    );
    std::fs::write(
        a.out.join("summary.md"),
        format!("{header}{}", summary_table(&points)),
    )?;
    let about = serde_json::json!({
        "checkpoint": checkpoint.display().to_string(),
        "split": "train", "episodes": a.episodes, "skip": a.skip,
        "every": a.every, "hold": a.hold, "driver": a.driver, "rl_actions": a.rl_actions,
        "perception": format!("{:?}", a.perception), "points": points.len(),
        "wall_s": wall_s, "binary": crate::binary_id(),
    });
    std::fs::write(
        a.out.join("comparison.json"),
        serde_json::to_string_pretty(&about)?,
    )?;
    print!("{header}");
    Ok(points)
}

/// A comparison's name in the picture: its directory's, with its stretch's driver when its
/// comparison.json says.
fn run_name(dir: &Path) -> String {
    let name = dir
        .file_name()
        .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into());
    let about: Option<serde_json::Value> = std::fs::read_to_string(dir.join("comparison.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    match about.as_ref().and_then(|v| v["driver"].as_str()) {
        Some(driver) => format!("{name} ({driver})"),
        None => name,
    }
}

/// branch_points.png of `runs`, each on the branch points all of them share; prints each run's
/// table on those points.
fn draw(png: &Path, runs: Vec<(String, Vec<BranchPoint>)>) -> Result<()> {
    let key = |p: &BranchPoint| (p.episode, p.step);
    let mut shared: BTreeSet<(u32, u32)> = runs[0].1.iter().map(key).collect();
    for (_, points) in &runs[1..] {
        let theirs: BTreeSet<(u32, u32)> = points.iter().map(key).collect();
        shared.retain(|k| theirs.contains(k));
    }
    let mut groups = Vec::new();
    for (name, points) in runs {
        let on: Vec<BranchPoint> = points
            .into_iter()
            .filter(|p| shared.contains(&key(p)))
            .collect();
        print!("\n{name}, {} points:\n\n{}", on.len(), summary_table(&on));
        groups.push((name, branch_groups(&on)));
    }
    let title = format!(
        "Stretches from Rule*'s states: won and lost outcomes ({} branch points)",
        shared.len()
    );
    aprr_plot::write_figure(
        png,
        &BranchPlot {
            runs: groups,
            title,
        },
    )?;
    Ok(())
}

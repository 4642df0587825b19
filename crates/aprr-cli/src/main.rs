//! `aprr`: the command line of the aprr system (episodes, render, eval, train, curve, bench,
//! calibrate-detector, collect, compare, compare-drivers, fit-decision, reproduce, polo-prior).

mod alloc_counter;
mod bench_map;
mod bench_train;
mod branch_plot;
mod calibration_plot;
mod cmd_bench;
mod cmd_calibrate;
mod cmd_collect;
mod cmd_compare;
mod cmd_compare_drivers;
mod cmd_curve;
mod cmd_episodes;
mod cmd_eval;
mod cmd_fit_decision;
mod cmd_polo_prior;
mod cmd_render;
mod cmd_render_map;
mod cmd_reproduce;
mod cmd_table;
mod cmd_train;
mod png;
mod replicate_plot;
mod scripted_walk;
mod shipped;
mod threads;

#[global_allocator]
static ALLOCATOR: alloc_counter::CountingAllocator = alloc_counter::CountingAllocator;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// APRR in Rust: a simulator, agents and evaluation for OVMM ObjectNav.
#[derive(Parser)]
#[command(name = "aprr", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Homes, episodes, category histograms and difficulty statistics of a split.
    Episodes(cmd_episodes::Args),
    /// Top-down and egocentric pictures of a home.
    Render(cmd_render::Args),
    /// The semantic map, frontier and plan after N steps of a scripted walk.
    RenderMap(cmd_render_map::Args),
    /// Evaluate an agent with a perception mode on a split.
    Eval(Box<cmd_eval::Args>),
    /// One markdown table of several evaluation runs.
    Table(cmd_table::Args),
    /// Two runs on the same episodes: differences with paired bootstrap intervals, McNemar
    Compare(cmd_compare::Args),
    /// APRR's two drivers from the same states: where a stretch of the Category Net turns
    /// Rule*'s episode (train episodes).
    CompareDrivers(cmd_compare_drivers::Args),
    /// APRR's Decision Net fitted to compare-drivers' branch points (held-out scores first).
    FitDecision(cmd_fit_decision::Args),
    /// The paper's Tables 1 and 2: every row the project can run, in both perception modes,
    /// with 95% intervals, paired differences to Rule* and the paper's claims checked.
    Reproduce(cmd_reproduce::Args),
    /// Speed benchmarks.
    Bench(cmd_bench::Args),
    /// Precision, recall and false positives of the simulated detector against its threshold.
    CalibrateDetector(cmd_calibrate::Args),
    /// Detector training frames with instance labels (YOLO-seg or COCO) from train homes.
    Collect(cmd_collect::Args),
    /// Count PoLo's object-location prior on the train homes (models/polo_prior.json).
    PoloPrior(cmd_polo_prior::Args),
    /// Train a policy with PPO (RL*: configs/rl_star.toml).
    Train(cmd_train::Args),
    /// Redraw a training run's learning curves from its metrics.jsonl.
    Curve(cmd_curve::Args),
}

/// The binary's version and the git commit it was built from, for run manifests.
pub fn binary_id() -> String {
    format!(
        "aprr {}, git {}",
        env!("CARGO_PKG_VERSION"),
        env!("APRR_GIT_COMMIT")
    )
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Episodes(a) => cmd_episodes::run(a),
        Command::Render(a) => cmd_render::run(a),
        Command::RenderMap(a) => cmd_render_map::run(a),
        Command::Eval(a) => cmd_eval::run(*a),
        Command::Table(a) => cmd_table::run(a),
        Command::Compare(a) => cmd_compare::run(a),
        Command::CompareDrivers(a) => cmd_compare_drivers::run(a),
        Command::FitDecision(a) => cmd_fit_decision::run(a),
        Command::Reproduce(a) => cmd_reproduce::run(a),
        Command::Bench(a) => cmd_bench::run(a),
        Command::CalibrateDetector(a) => cmd_calibrate::run(a),
        Command::Collect(a) => cmd_collect::run(a),
        Command::PoloPrior(a) => cmd_polo_prior::run(a),
        Command::Train(a) => cmd_train::run(a),
        Command::Curve(a) => cmd_curve::run(a),
    }
}

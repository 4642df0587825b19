//! `aprr collect`: detector training frames and labels from train homes (paper Sec. 3.3).

use crate::cmd_episodes::load_config;
use crate::threads;
use anyhow::{Result, ensure};
use aprr_agent::AgentKind;
use aprr_collect::{CollectConfig, LabelFormat, collect};
use aprr_sim::HomeLibrary;
use aprr_types::Split;
use clap::Parser;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `aprr collect`.
#[derive(Parser)]
pub struct Args {
    /// The exploration agent that gathers the frames (the paper: frontier-based exploration).
    #[arg(long, value_enum, default_value_t = AgentKind::Fbe)]
    agent: AgentKind,
    /// Homes to collect in: only `train` is accepted (val homes are the benchmark's test set).
    #[arg(long, value_enum, default_value_t = Split::Train)]
    split: Split,
    /// Frames to write.
    #[arg(long, default_value_t = 1000)]
    frames: u32,
    /// Keep every N-th frame of an episode.
    #[arg(long, default_value_t = 10)]
    every: u32,
    /// Smallest instance labelled, in visible pixels.
    #[arg(long, default_value_t = 4)]
    min_pixels: u32,
    /// The last N train homes go to the `holdout` subset (the detector's own validation frames).
    #[arg(long, default_value_t = 4)]
    holdout_homes: u32,
    /// Label format.
    #[arg(long, value_enum, default_value_t = LabelFormat::YoloSeg)]
    format: LabelFormat,
    /// Seed of the train episode stream.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Simulator config (TOML): its camera sets the frame size.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Output folder (created; existing frames of the same names are overwritten).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    ensure!(
        a.split == Split::Train,
        "collect gathers detector training data from train homes only: --split val would train \
         the detector on the benchmark's test homes"
    );
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = threads::capped(a.threads.unwrap_or(cores))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let library = Arc::new(HomeLibrary::new(load_config(&a.config)?));
    let config = CollectConfig {
        agent: a.agent,
        frames: a.frames,
        every: a.every,
        min_pixels: a.min_pixels,
        seed: a.seed,
        holdout_homes: a.holdout_homes,
        format: a.format,
        out: a.out.clone(),
    };
    let terminal = std::io::stderr().is_terminal();
    let mut progress = |n: u32| {
        if terminal {
            eprint!("\rcollect: {n}/{} frames", config.frames);
        } else {
            eprintln!("collect: {n}/{} frames", config.frames);
        }
    };
    let s = pool.install(|| collect(&library, &config, &mut progress))?;
    if terminal {
        eprintln!();
    }
    println!(
        "{} frames ({} holdout) with {} labelled instances from {} train homes, {} episodes of {}; \
         {} labels in {}",
        s.frames,
        s.holdout_frames,
        s.instances,
        s.homes.len(),
        s.episodes,
        s.agent,
        s.format,
        a.out.display()
    );
    Ok(())
}

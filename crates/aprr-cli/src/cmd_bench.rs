//! `aprr bench`: speed benchmarks of the system's stages.

use crate::cmd_episodes::load_config;
use anyhow::Result;
use aprr_sim::{Env, HomeLibrary, parse_resolution, val_episodes};
use aprr_types::Action;
use clap::{Parser, Subcommand};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Arguments of `aprr bench`.
#[derive(Parser)]
pub struct Args {
    #[command(subcommand)]
    what: What,
}

#[derive(Subcommand)]
enum What {
    /// Simulator steps per second: reset + random-action stepping with RGB-D + instance rendering.
    Sim(SimArgs),
    /// Map update and planner times on recorded frames of val episodes (one core).
    Map(MapArgs),
    /// End-to-end environment steps per second of PPO training.
    Train(TrainArgs),
}

/// Arguments of `aprr bench train`.
#[derive(Parser)]
struct TrainArgs {
    /// Training config (TOML); default: the defaults of `configs/rl_star.toml`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Timed updates (after one warm-up update).
    #[arg(long, default_value_t = 3)]
    updates: usize,
    /// Start from these weights (safetensors) instead of a fresh network: a trained policy runs
    /// long episodes, a fresh one resets every few steps.
    #[arg(long)]
    weights: Option<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
}

/// Arguments of `aprr bench map`.
#[derive(Parser)]
struct MapArgs {
    /// Val episodes to record (spread over the 12 homes).
    #[arg(long, default_value_t = 12)]
    episodes: u32,
    /// Steps of the scripted walk per episode.
    #[arg(long, default_value_t = 200)]
    steps: u32,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Arguments of `aprr bench sim`.
#[derive(Parser)]
struct SimArgs {
    /// Render resolution, HEIGHTxWIDTH (portrait like the Stretch head camera).
    #[arg(long, default_value = "160x120")]
    resolution: String,
    /// Worker threads, each stepping its own environments.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Environments each thread steps in turn, one step each (a vector environment's thread
    /// steps several; 1: one environment per thread).
    #[arg(long, default_value_t = 1)]
    envs_per_thread: usize,
    /// Steps per thread.
    #[arg(long, default_value_t = 20_000)]
    steps: u64,
    /// Episode length before a reset (steps).
    #[arg(long, default_value_t = 200)]
    episode_steps: u32,
    /// Render depth and instance ids only, no colour (what an evaluation or training with the
    /// `gt` or simulated detector runs).
    #[arg(long)]
    no_rgb: bool,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
}

#[derive(Serialize)]
struct SimReport {
    steps_per_s: f64,
    resolution: String,
    rgb: bool,
    threads: usize,
    envs_per_thread: usize,
    steps: u64,
    resets: u64,
    mean_reset_ms: f64,
    max_home_mb: f64,
    peak_rss_mb: f64,
}

/// Peak resident memory of this process (MB), from /proc/self/status; 0 where unavailable.
fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .map(str::to_owned)
        })
        .and_then(|l| {
            l.split_whitespace()
                .nth(1)
                .and_then(|v| v.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

pub fn run(a: Args) -> Result<()> {
    match a.what {
        What::Sim(s) => bench_sim(s),
        What::Map(m) => crate::bench_map::bench_map(m.episodes, m.steps, m.json, &m.config),
        What::Train(t) => crate::bench_train::bench_train(&t.config, &t.weights, t.updates, t.json),
    }
}

fn bench_sim(a: SimArgs) -> Result<()> {
    let (h, w) = parse_resolution(&a.resolution)?;
    anyhow::ensure!(a.threads >= 1, "--threads must be at least 1");
    anyhow::ensure!(
        (1..=64).contains(&a.envs_per_thread),
        "--envs-per-thread must be in 1..=64, got {}",
        a.envs_per_thread
    );
    anyhow::ensure!(
        a.steps >= 1 && a.episode_steps >= 1,
        "--steps and --episode-steps must be at least 1"
    );
    let config = load_config(&a.config)?;
    let library = Arc::new(HomeLibrary::new(config.clone()));
    // Homes and the episode list are built before timing starts.
    let episodes = val_episodes(&library)?;
    let mut cfg = config;
    (cfg.camera.height, cfg.camera.width) = (h, w);
    let start = Instant::now();
    let results: Vec<Result<(u64, f64, f64)>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..a.threads)
            .map(|t| {
                let (library, cfg, episodes) = (library.clone(), cfg.clone(), &episodes);
                let run = Run {
                    rgb: !a.no_rgb,
                    steps: a.steps,
                    episode_steps: a.episode_steps,
                    envs: a.envs_per_thread,
                    threads: a.threads,
                };
                s.spawn(move || worker(library, cfg, episodes, t, run))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("bench worker panicked"))
            .collect()
    });
    let wall = start.elapsed().as_secs_f64();
    let (mut resets, mut reset_s, mut mem) = (0, 0.0, 0.0f64);
    for r in results {
        let (n, s, m) = r?;
        resets += n;
        reset_s += s;
        mem = mem.max(m);
    }
    let report = SimReport {
        steps_per_s: (a.steps * a.threads as u64) as f64 / wall,
        resolution: format!("{h}x{w}"),
        rgb: !a.no_rgb,
        threads: a.threads,
        envs_per_thread: a.envs_per_thread,
        steps: a.steps * a.threads as u64,
        resets,
        mean_reset_ms: 1e3 * reset_s / resets.max(1) as f64,
        max_home_mb: mem / 1e6,
        peak_rss_mb: peak_rss_mb(),
    };
    if a.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "sim {}{}: {:.0} steps/s on {} thread(s) x {} environment(s) ({} steps, {} resets, {:.1} ms per reset, home + field {:.1} MB, peak RSS {:.0} MB)",
            report.resolution,
            if report.rgb { "" } else { " (no rgb)" },
            report.steps_per_s,
            report.threads,
            report.envs_per_thread,
            report.steps,
            report.resets,
            report.mean_reset_ms,
            report.max_home_mb,
            report.peak_rss_mb
        );
    }
    Ok(())
}

/// What one bench thread runs.
#[derive(Clone, Copy)]
struct Run {
    /// Observations carry colour.
    rgb: bool,
    /// Steps in all, over its environments.
    steps: u64,
    /// Episode length before a reset.
    episode_steps: u32,
    /// Environments stepped in turn.
    envs: usize,
    /// Threads in all.
    threads: usize,
}

/// One thread's loop: its environments stepped in turn, random actions (no STOP). Of the
/// `n = threads * envs` environments, environment `g = thread * envs + j` plays the val list's
/// positions `g, g + n, g + 2n, ...`, as environment `g` of an `n`-environment
/// `aprr.VecObjectNavEnv` does, so that every thread count and the vector env step the same
/// episodes for the same steps in all. Returns (resets, seconds in reset, largest home + field
/// bytes).
fn worker(
    library: Arc<HomeLibrary>,
    cfg: aprr_sim::SimConfig,
    episodes: &[aprr_sim::Episode],
    thread: usize,
    run: Run,
) -> Result<(u64, f64, f64)> {
    let n = run.threads * run.envs;
    // Each environment with the steps left in its episode and its next list position.
    let mut envs: Vec<(Env, u32, usize)> = (0..run.envs)
        .map(|j| {
            let mut env = Env::with_config(library.clone(), cfg.clone());
            env.set_rgb(run.rgb);
            (env, 0, thread * run.envs + j)
        })
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(thread as u64);
    let (mut resets, mut reset_s, mut mem) = (0u64, 0.0, 0.0f64);
    for s in 0..run.steps {
        let (env, left, next) = &mut envs[(s % run.envs as u64) as usize];
        if *left == 0 {
            let t = Instant::now();
            env.reset(&episodes[*next % episodes.len()])?;
            reset_s += t.elapsed().as_secs_f64();
            resets += 1;
            *next += n;
            *left = run.episode_steps;
            let bytes = env.home().map_or(0, |h| h.memory_bytes())
                + env.geometry().map_or(0, |g| g.field.memory_bytes());
            mem = mem.max(bytes as f64);
        }
        let action = [
            Action::MoveForward,
            Action::MoveForward,
            Action::TurnLeft,
            Action::TurnRight,
        ][rng.random_range(0..4)];
        env.step(action)?;
        *left -= 1;
    }
    Ok((resets, reset_s, mem))
}

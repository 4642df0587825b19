//! `aprr train`: PPO training of a policy (RL*: `configs/rl_star.toml`; the last mile:
//! `configs/last_mile.toml`; APRR's stages: `configs/aprr_stage1.toml`, the Decision Net of
//! `configs/aprr_stage2.toml`) on the train split, with
//! a progress bar, checkpoints, `metrics.jsonl`, a learning curve and `--resume`.

use anyhow::{Context, Result};
use aprr_train::{
    LastMileEnvs, ObjectNavEnvs, RunOptions, TaskKind, TrainConfig, run_decision_training,
    run_training,
};
use clap::Parser;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `aprr train`.
#[derive(Parser)]
pub struct Args {
    /// Training config (TOML; it may name a `base` config). Default: `configs/rl_star.toml`, or
    /// with --resume the run's own `config.toml`.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run directory (config.toml, metrics.jsonl, learning_curve.svg and .png, checkpoint/,
    /// model.safetensors).
    #[arg(long)]
    out: PathBuf,
    /// Continue the run in --out from its last checkpoint, as if it had not stopped.
    #[arg(long)]
    resume: bool,
    /// Budget in environment steps (overrides the config's total_env_steps).
    #[arg(long)]
    total_env_steps: Option<u64>,
    /// Seed of the run (overrides the config's `seed`): weights, sampling, the episode stream.
    #[arg(long)]
    seed: Option<u64>,
    /// Weights the run starts from (overrides the config's `init_weights`).
    #[arg(long)]
    init_weights: Option<PathBuf>,
    /// Print the resolved config (the `base` chain merged, defaults filled in) and exit.
    #[arg(long)]
    print_config: bool,
    /// Worker threads (environments and tensor kernels).
    #[arg(long, default_value_t = 2)]
    threads: usize,
}

pub fn run(a: Args) -> Result<()> {
    let path = match (&a.config, a.resume) {
        (Some(p), _) => p.clone(),
        (None, true) => a.out.join("config.toml"),
        (None, false) => crate::shipped::shipped_file("configs/rl_star.toml")?,
    };
    let mut config = TrainConfig::from_toml_file(&path)?;
    if let Some(n) = a.total_env_steps {
        config.total_env_steps = n;
    }
    if let Some(s) = a.seed {
        config.seed = s;
    }
    if let Some(w) = &a.init_weights {
        config.init_weights = w.display().to_string();
    }
    if a.print_config {
        print!("{}", config.to_toml()?);
        return Ok(());
    }
    let threads = crate::threads::capped(a.threads)?;
    // `aprr reproduce --train-seeds` trains after evaluating: the global pool then exists
    // already, with the same thread count, and is kept.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build_global();
    if pool.is_err() && rayon::current_num_threads() != threads {
        pool.context("could not start the worker threads")?;
    }
    let name = a
        .out
        .file_name()
        .map_or("run".to_string(), |n| n.to_string_lossy().into_owned());
    let options = RunOptions {
        out: a.out.clone(),
        resume: a.resume,
        progress: std::io::stderr().is_terminal(),
        name,
    };
    let history = match config.task.kind {
        TaskKind::Objectnav => {
            let envs = ObjectNavEnvs::new(&config)?;
            run_training(config, envs, &options)?
        }
        TaskKind::LastMile => {
            let envs = LastMileEnvs::new(&config)?;
            run_training(config, envs, &options)?
        }
        TaskKind::AprrStage1 => {
            let envs = ObjectNavEnvs::new(&config)?;
            run_training(config, envs, &options)?
        }
        TaskKind::AprrStage2 => {
            let envs = ObjectNavEnvs::new(&config)?;
            run_decision_training(config, envs, &options)?
        }
    };
    if let Some(m) = history.last() {
        println!(
            "{} updates, {} env steps in {:.0} s: success {:.3}, return {:.2} (last 100 episodes); wrote {}/model.safetensors",
            m.update,
            m.env_steps,
            m.wall_s,
            m.success_rate,
            m.mean_return,
            a.out.display()
        );
    }
    Ok(())
}

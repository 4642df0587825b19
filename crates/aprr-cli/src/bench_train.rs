//! `aprr bench train`: end-to-end environment steps per second of PPO training with a config
//! (default `configs/rl_star.toml`'s values), and where the time goes.

use anyhow::Result;
use aprr_train::{ObjectNavEnvs, TrainConfig, Trainer, UpdateMetrics};
use serde::Serialize;
use std::path::PathBuf;

#[derive(Serialize)]
struct TrainReport {
    env_steps_per_s: f64,
    updates: usize,
    env_steps: u64,
    wall_s: f64,
    env_wall_s: f64,
    inference_s: f64,
    learning_s: f64,
    sim_cpu_s: f64,
    perception_cpu_s: f64,
    num_envs: usize,
    rollout_steps: usize,
    threads: usize,
}

/// Times `updates` PPO updates after one warm-up update.
pub fn bench_train(
    config: &Option<PathBuf>,
    weights: &Option<PathBuf>,
    updates: usize,
    json: bool,
) -> Result<()> {
    anyhow::ensure!(updates >= 1, "--updates must be at least 1");
    let config = match config {
        Some(p) => TrainConfig::from_toml_file(p)?,
        None => TrainConfig::default(),
    };
    let envs = ObjectNavEnvs::new(&config)?;
    let mut trainer = Trainer::new(config.clone(), envs)?;
    if let Some(w) = weights {
        trainer.load_weights(w)?;
    }
    trainer.update()?;
    let ms: Vec<UpdateMetrics> = (0..updates)
        .map(|_| trainer.update())
        .collect::<Result<_, _>>()?;
    let sum = |f: fn(&UpdateMetrics) -> f64| ms.iter().map(f).sum::<f64>();
    let steps = config.batch_steps() * updates as u64;
    let wall = ms
        .iter()
        .map(|m| config.batch_steps() as f64 / m.steps_per_s)
        .sum::<f64>();
    let r = TrainReport {
        env_steps_per_s: steps as f64 / wall,
        updates,
        env_steps: steps,
        wall_s: wall,
        env_wall_s: sum(|m| m.env_wall_s),
        inference_s: sum(|m| m.inference_s),
        learning_s: sum(|m| m.learning_s),
        sim_cpu_s: sum(|m| m.sim_s),
        perception_cpu_s: sum(|m| m.perception_s),
        num_envs: config.num_envs,
        rollout_steps: config.rollout_steps,
        threads: rayon::current_num_threads(),
    };
    if json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{:.0} env steps/s end to end ({} updates of {} envs x {} steps, {} threads): environments {:.1} s (sim {:.1} + perception {:.1} CPU s), inference {:.1} s, learning {:.1} s of {:.1} s",
            r.env_steps_per_s,
            updates,
            r.num_envs,
            r.rollout_steps,
            r.threads,
            r.env_wall_s,
            r.sim_cpu_s,
            r.perception_cpu_s,
            r.inference_s,
            r.learning_s,
            r.wall_s
        );
    }
    Ok(())
}

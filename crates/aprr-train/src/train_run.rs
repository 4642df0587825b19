//! A training run in a directory: `config.toml`, `metrics.jsonl` (one line per update),
//! `learning_curve.svg`, `checkpoint/` (every `checkpoint_every` updates and at the end) and
//! `model.safetensors` (the latest network, for `aprr eval --agent rl --checkpoint`), with
//! `snapshot_every` also `snapshots/model_<env steps>.safetensors`. With
//! `resume`, the run continues from `checkpoint/` exactly as if it had not stopped.

use crate::error::{TrainError, TrainResult, io_error};
use crate::learning_curve::write_learning_curves;
use crate::train_checkpoint::{load_train_checkpoint, save_train_checkpoint, whole_checkpoint_dir};
use crate::train_config::TrainConfig;
use crate::trainer::Trainer;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::VecEnv;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Where and how to run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// The run's directory.
    pub out: PathBuf,
    /// Continue from `out/checkpoint` instead of starting afresh.
    pub resume: bool,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
    /// Name shown on the learning curve.
    pub name: String,
}

/// Runs `config` on `envs` to its step budget. Returns every update's metrics (of this and
/// earlier sessions of the run).
pub fn run_training<E: VecEnv>(
    config: TrainConfig,
    envs: E,
    options: &RunOptions,
) -> TrainResult<Vec<UpdateMetrics>> {
    let out = &options.out;
    let _lock = open_run_dir(options)?;
    let mut trainer = Trainer::new(config.clone(), envs)?;
    let metrics_path = out.join("metrics.jsonl");
    let mut history = Vec::new();
    if options.resume {
        load_train_checkpoint(&mut trainer, &out.join("checkpoint"))?;
        history = read_metrics(&metrics_path, trainer.updates())?;
    }
    let text = config.to_toml()?;
    aprr_run_dir::atomic_write(&out.join("config.toml"), text.as_bytes())?;
    write_metrics(&metrics_path, &history)?;
    let bar = progress_bar(options, &config, trainer.env_steps());
    let finished_before = trainer.finished();
    while !trainer.finished() {
        let m = trainer.update()?;
        append_metric(&metrics_path, &m)?;
        bar.set_position(m.env_steps.min(config.total_env_steps));
        bar.set_message(if m.phase == "stop-head" {
            format!(
                "STOP head precision {:.2}, recall {:.2}, {:.0} steps/s",
                m.stop_precision, m.stop_recall, m.steps_per_s
            )
        } else {
            format!(
                "success {:.2}, return {:.2}, {:.0} steps/s",
                m.success_rate, m.mean_return, m.steps_per_s
            )
        });
        if !options.progress
            && (trainer.updates().is_multiple_of(config.checkpoint_every) || trainer.finished())
        {
            // No terminal (a batch job): a plain line per checkpoint shows it is alive.
            eprintln!(
                "update {} ({}), {}/{} env steps, {:.0} s: success {:.3}, return {:.2}, {:.0} steps/s",
                m.update,
                m.phase,
                m.env_steps,
                config.total_env_steps,
                m.wall_s,
                m.success_rate,
                m.mean_return,
                m.steps_per_s
            );
        }
        history.push(m);
        if trainer.updates() % config.checkpoint_every == 0 || trainer.finished() {
            checkpoint(&trainer, out, &options.name, &history)?;
            publish_model(out, &config, trainer.updates(), trainer.env_steps())?;
        }
    }
    bar.finish_and_clear();
    if finished_before {
        // A finished run resumed: no update, no checkpoint; redraw its curves (a newer build's).
        write_learning_curves(out, &options.name, &history)?;
    }
    Ok(history)
}

/// Creates the run directory, takes its lock (held while the returned guard lives) and, for a
/// fresh run, refuses a directory that holds a checkpoint already.
pub(crate) fn open_run_dir(options: &RunOptions) -> TrainResult<aprr_run_dir::RunLock> {
    let out = &options.out;
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let lock = aprr_run_dir::RunLock::acquire(out)?;
    if !options.resume && whole_checkpoint_dir(&out.join("checkpoint")).exists() {
        return Err(TrainError::Config {
            field: out.display().to_string(),
            message: "holds a run already: pass --resume to continue it or choose another --out"
                .into(),
        });
    }
    Ok(lock)
}

fn checkpoint<E: VecEnv>(
    trainer: &Trainer<E>,
    out: &Path,
    name: &str,
    history: &[UpdateMetrics],
) -> TrainResult<()> {
    save_train_checkpoint(trainer, &out.join("checkpoint"))?;
    write_learning_curves(out, name, history)
}

/// Copies the checkpoint's network (just written) to `model.safetensors` and, at a multiple of
/// `snapshot_every` updates, to `snapshots/model_<env steps>.safetensors`.
pub(crate) fn publish_model(
    out: &Path,
    config: &TrainConfig,
    updates: u64,
    env_steps: u64,
) -> TrainResult<()> {
    let from = out.join("checkpoint/model.safetensors");
    let bytes = std::fs::read(&from).map_err(io_error(&from))?;
    aprr_run_dir::atomic_write(&out.join("model.safetensors"), &bytes)?;
    if config.snapshot_every > 0 && updates.is_multiple_of(config.snapshot_every) {
        let dir = out.join("snapshots");
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        let path = dir.join(format!("model_{env_steps}.safetensors"));
        aprr_run_dir::atomic_write(&path, &bytes)?;
    }
    Ok(())
}

pub(crate) fn progress_bar(options: &RunOptions, config: &TrainConfig, done: u64) -> ProgressBar {
    let bar = if options.progress {
        ProgressBar::new(config.total_env_steps)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "[{bar:40}] {pos}/{len} env steps, {elapsed} elapsed, ETA {eta} | {msg}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_position(done);
    bar
}

/// The metrics of updates `1..=updates` from `path` (a resumed run drops lines written after its
/// checkpoint).
pub fn read_metrics(path: &Path, updates: u64) -> TrainResult<Vec<UpdateMetrics>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io_error(path)(e)),
    };
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let Ok(m) = serde_json::from_str::<UpdateMetrics>(line) else {
            if i + 1 == text.lines().count() {
                break; // a line cut off by an interruption
            }
            return Err(TrainError::Io {
                path: path.display().to_string(),
                message: format!("line {} is not a metrics record", i + 1),
            });
        };
        if m.update <= updates {
            out.push(m);
        }
    }
    Ok(out)
}

/// Rewrites `metrics.jsonl` with exactly `metrics`, atomically.
pub(crate) fn write_metrics(path: &Path, metrics: &[UpdateMetrics]) -> TrainResult<()> {
    let mut text = String::new();
    for m in metrics {
        text.push_str(&serde_json::to_string(m).expect("serialisable"));
        text.push('\n');
    }
    Ok(aprr_run_dir::atomic_write(path, text.as_bytes())?)
}

pub(crate) fn append_metric(path: &Path, m: &UpdateMetrics) -> TrainResult<()> {
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(path)
        .map_err(io_error(path))?;
    writeln!(f, "{}", serde_json::to_string(m).expect("serialisable")).map_err(io_error(path))
}

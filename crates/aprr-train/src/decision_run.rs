//! A stage-2 run in a directory, laid out like every training run (`config.toml`,
//! `metrics.jsonl` with lambda's mean and spread per update, learning curves, `checkpoint/`,
//! `model.safetensors`, here an `aprr-explore` file for `aprr eval --agent aprr`; `snapshots/`
//! with `snapshot_every`), and
//! `lambda_fd.png`, lambda against F and D over the last rollout; `resume` continues from
//! `checkpoint/`.

use crate::decision_checkpoint::{load_decision_checkpoint, save_decision_checkpoint};
use crate::decision_trainer::DecisionTrainer;
use crate::error::TrainResult;
use crate::lambda_plot::write_lambda_plot;
use crate::learning_curve::write_learning_curves;
use crate::objectnav_envs::ObjectNavEnvs;
use crate::train_config::TrainConfig;
use crate::train_run::{
    RunOptions, append_metric, open_run_dir, progress_bar, publish_model, read_metrics,
    write_metrics,
};
use crate::update_metrics::UpdateMetrics;

/// Trains stage 2 to `config.total_env_steps`, checkpointing every `checkpoint_every` updates
/// and at the end. Returns every update's metrics (a resumed run's earlier ones included).
pub fn run_decision_training(
    config: TrainConfig,
    envs: ObjectNavEnvs,
    options: &RunOptions,
) -> TrainResult<Vec<UpdateMetrics>> {
    let out = &options.out;
    let _lock = open_run_dir(options)?;
    let mut trainer = DecisionTrainer::new(config.clone(), envs)?;
    let metrics_path = out.join("metrics.jsonl");
    let mut history = Vec::new();
    if options.resume {
        load_decision_checkpoint(&mut trainer, &out.join("checkpoint"))?;
        history = read_metrics(&metrics_path, trainer.updates())?;
    }
    aprr_run_dir::atomic_write(&out.join("config.toml"), config.to_toml()?.as_bytes())?;
    write_metrics(&metrics_path, &history)?;
    let bar = progress_bar(options, &config, trainer.env_steps());
    while !trainer.finished() {
        let m = trainer.update()?;
        append_metric(&metrics_path, &m)?;
        bar.set_position(m.env_steps.min(config.total_env_steps));
        let line = format!(
            "success {:.2}, return {:.2}, lambda {:.3} +- {:.3} (gradient z {:+.1}; along F \
             {:+.1}, D {:+.1}, progress {:+.1}; signal/noise {:.2}), overrules {:.3}, {:.0} steps/s",
            m.success_rate,
            m.mean_return,
            m.lambda_mean,
            m.lambda_std,
            m.lambda_grad_z,
            m.lambda_grad_z_visits,
            m.lambda_grad_z_density,
            m.lambda_grad_z_progress,
            m.decision_grad_snr,
            m.overrule_share,
            m.steps_per_s
        );
        bar.set_message(line.clone());
        let at_checkpoint =
            trainer.updates().is_multiple_of(config.checkpoint_every) || trainer.finished();
        if !options.progress {
            // A batch job: a plain line per update (lambda collapsing shows at once).
            eprintln!(
                "update {}, {}/{} env steps: {line}",
                m.update, m.env_steps, config.total_env_steps
            );
        }
        history.push(m);
        if at_checkpoint {
            let dir = out.join("checkpoint");
            save_decision_checkpoint(&trainer, &dir)?;
            publish_model(out, &config, trainer.updates(), trainer.env_steps())?;
            write_learning_curves(out, &options.name, &history)?;
            let title = format!(
                "{}: lambda over update {}'s rollout",
                options.name,
                trainer.updates()
            );
            write_lambda_plot(&out.join("lambda_fd.png"), &title, &trainer.lambda_points())?;
        }
    }
    bar.finish_and_clear();
    Ok(history)
}

//! PPO training of the neural policies (TASK.md section 7), CleanRL / DD-PPO style: vectorized
//! environments with auto-reset ([`VecEnv`]: the ObjectNav task and a tiny corridor for tests),
//! rollout storage, GAE, the clipped PPO losses, global-norm gradient clipping, Adam, resumable
//! checkpoints, `metrics.jsonl` and learning curves.

mod branch_fit;
mod corridor;
mod critic_warmup;
mod decision_checkpoint;
mod decision_diagnostics;
mod decision_run;
mod decision_trainer;
mod env_snapshot;
mod error;
mod explore_reward;
mod gae;
mod grad_clip;
mod gradient_snr;
mod held_driver_loss;
mod imitation;
mod label_source;
mod lambda_gradient;
mod lambda_plot;
mod lambda_prior;
mod last_mile_envs;
mod last_mile_reward;
mod last_mile_task;
mod learning_curve;
mod objectnav_envs;
mod objectnav_reward;
mod polo_prior_counts;
mod ppo;
mod ppo_loss;
mod rollout;
mod stop_head_training;
mod train_checkpoint;
mod train_config;
mod train_run;
mod trainer;
mod training_phase;
mod update_metrics;
mod vec_env;
mod viewpoint_expert;

pub use branch_fit::{
    BranchFitConfig, BranchSample, HeldOut, cross_validate, fit_branches, held_out_scores, lambdas,
    win_share,
};
pub use corridor::CorridorEnvs;
pub use decision_checkpoint::{
    DECISION_CHECKPOINT_VERSION, load_decision_checkpoint, save_decision_checkpoint,
};
pub use decision_run::run_decision_training;
pub use decision_trainer::DecisionTrainer;
pub use error::{TrainError, TrainResult};
pub use explore_reward::{ExploreRewardConfig, ExploreStep, explore_reward};
pub use gae::compute_gae;
pub use grad_clip::{clip_global_norm, global_norm};
pub use imitation::ImitationStats;
pub use label_source::LabelSource;
pub use lambda_plot::{LambdaPoint, write_lambda_plot};
pub use last_mile_envs::{LastMileEnvs, StopStart};
pub use last_mile_reward::{
    PerceptionScore, StopPlace, perception_score, step_reward, stop_succeeds,
};
pub use last_mile_task::LastMileTaskConfig;
pub use learning_curve::{write_learning_curve, write_learning_curves};
pub use objectnav_envs::ObjectNavEnvs;
pub use polo_prior_counts::count_polo_prior;
pub use ppo::PpoStats;
pub use ppo_loss::{
    LossCoefficients, LossTargets, PpoLoss, normalize_advantages, ppo_loss, ppo_loss_of_log_probs,
};
pub use rollout::{Rollout, explained_variance};
pub use stop_head_training::StopHeadStats;
pub use train_checkpoint::{
    TRAIN_CHECKPOINT_VERSION, load_train_checkpoint, save_train_checkpoint,
};
pub use train_config::{
    AprrStageConfig, ImitationConfig, OptimizerConfig, PpoConfig, StopHeadTrainingConfig,
    TaskConfig, TaskKind, TrainConfig,
};
pub use train_run::{RunOptions, read_metrics, run_training};
pub use trainer::{STATS_WINDOW, Trainer, TrainerState};
pub use update_metrics::UpdateMetrics;
pub use vec_env::{EnvTimings, EpisodeStats, StepInfo, VecEnv};
pub use viewpoint_expert::viewpoint_expert_action;

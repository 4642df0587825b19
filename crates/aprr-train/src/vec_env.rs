//! N environments stepped together, with auto-reset: the trainer's view of any task.

use crate::error::TrainResult;
use crate::label_source::LabelSource;
use aprr_policy::{NetConfig, ObsBatch};
use aprr_types::Action;

/// A finished episode's statistics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EpisodeStats {
    /// Sum of rewards.
    pub episode_return: f32,
    /// Whether the task counted it a success.
    pub success: bool,
    /// Steps taken.
    pub steps: u32,
}

/// What one environment reports after a step.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct StepInfo {
    /// The step's reward.
    pub reward: f32,
    /// The episode ended with this step (the environment has already reset).
    pub done: bool,
    /// Statistics of the episode that just ended, when `done`.
    pub episode: Option<EpisodeStats>,
}

/// Seconds spent per stage since the environments were made.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnvTimings {
    /// Simulation (physics, rendering), summed over environments (CPU seconds).
    pub sim_s: f64,
    /// Perception, mapping and observation encoding, summed over environments (CPU seconds).
    pub perception_s: f64,
}

/// N environments; their training labels (expert actions, STOP successes) come from
/// [`LabelSource`].
pub trait VecEnv: LabelSource {
    /// Number of environments.
    fn num_envs(&self) -> usize;

    /// Writes every environment's current observation into `obs` (`obs.n == num_envs`).
    fn observe(&mut self, config: &NetConfig, obs: &mut ObsBatch) -> TrainResult<()>;

    /// Applies one action per environment; finished episodes reset at once.
    fn step(&mut self, actions: &[Action], out: &mut [StepInfo]) -> TrainResult<()>;

    /// What it takes to rebuild the current state (for resuming a run).
    fn snapshot(&self) -> serde_json::Value;

    /// Rebuilds the state from a [`snapshot`](Self::snapshot).
    fn restore(&mut self, snapshot: &serde_json::Value) -> TrainResult<()>;

    /// Time spent so far.
    fn timings(&self) -> EnvTimings;
}

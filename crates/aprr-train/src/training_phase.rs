//! A training phase: what one update learns, how its rollout chooses and stores actions, and
//! the statistics it reports. The trainer runs the phases in sequence ([`Trainer::phase`]):
//! STOP-head training, imitation, then PPO. A new phase is a new file implementing this trait
//! and one line in that schedule.

use crate::error::TrainResult;
use crate::trainer::Trainer;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::VecEnv;
use aprr_policy::{ActionSelection, PolicyStep};
use aprr_types::Action;

/// One kind of update.
pub(crate) trait TrainingPhase<E: VecEnv> {
    /// The phase's name in `metrics.jsonl`.
    fn name(&self) -> &'static str;

    /// Whether the phase reads the expert's actions (when none does any more, the expert is
    /// released).
    fn uses_expert(&self) -> bool {
        false
    }

    /// How the rollout turns the policy's distribution into its sample.
    fn selection(&self) -> ActionSelection {
        ActionSelection::Sample
    }

    /// Called at every rollout step after inference (`out`), before the actions are chosen:
    /// gathers the step's labels.
    fn label_step(&self, trainer: &mut Trainer<E>, out: &PolicyStep) -> TrainResult<()> {
        let _ = (trainer, out);
        Ok(())
    }

    /// The distribution the rollout samples from, given the actor's `probs` and the STOP head's
    /// probability `stop` (when the network has a head): `probs` unless the phase gates them.
    fn distribution(&self, trainer: &Trainer<E>, probs: [f32; 4], stop: Option<f32>) -> [f32; 4] {
        let _ = (trainer, stop);
        probs
    }

    /// The action environment `env` executes and the one the rollout stores (whose
    /// log-probability it keeps), given the policy's sample.
    fn act(&self, trainer: &mut Trainer<E>, env: usize, sampled: Action) -> (Action, Action) {
        let _ = (trainer, env);
        (sampled, sampled)
    }

    /// Learns from the rollout (GAE `advantages` and `returns` over it) and writes the phase's
    /// statistics into `metrics`.
    fn learn(
        &self,
        trainer: &mut Trainer<E>,
        advantages: &[f32],
        returns: &[f32],
        metrics: &mut UpdateMetrics,
    );
}

//! Behaviour cloning / DAgger from the expert (Rule*; ours, not the paper's RL*): the expert
//! labels every rollout step; the executed action is the expert's with a share falling from 1 to
//! `imitation.expert_share_end` over the phase (Ross et al. 2011), else the policy's own sample.
//! The update is a weighted cross-entropy to the labels, plus (with `imitation.value_coef` > 0)
//! the critic head's regression on the returns from the detached hidden state, so the value
//! loss shapes only the critic head and never the trunk the actor imitates with.

use crate::error::{TrainError, TrainResult};
use crate::ppo_loss::bc_loss;
use crate::rollout::gather;
use crate::trainer::Trainer;
use crate::training_phase::TrainingPhase;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::VecEnv;
use aprr_policy::PolicyStep;
use aprr_types::Action;
use rand::Rng;

/// Imitation of the expert.
pub(crate) struct Imitation;

/// The means over an update's minibatches.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImitationStats {
    /// Weighted cross-entropy to the expert's labels.
    pub cross_entropy: f32,
    /// The critic head's regression loss on the returns (0 without `value_coef`).
    pub value_loss: f32,
    /// Fraction of steps where the policy's most probable action is the label.
    pub accuracy: f32,
    /// Global gradient norm before clipping.
    pub grad_norm: f32,
}

impl ImitationStats {
    fn write_into(self, m: &mut UpdateMetrics) {
        m.bc_loss = self.cross_entropy;
        m.value_loss = self.value_loss;
        m.bc_accuracy = self.accuracy;
        m.grad_norm = self.grad_norm;
    }
}

impl<E: VecEnv> TrainingPhase<E> for Imitation {
    fn name(&self) -> &'static str {
        "bc"
    }

    fn uses_expert(&self) -> bool {
        true
    }

    fn label_step(&self, t: &mut Trainer<E>, _out: &PolicyStep) -> TrainResult<()> {
        if t.envs.expert_actions(&mut t.labels) {
            return Ok(());
        }
        Err(TrainError::Config {
            field: "imitation.env_steps".into(),
            message: "behaviour cloning needs environments with an expert".into(),
        })
    }

    fn act(&self, t: &mut Trainer<E>, env: usize, sampled: Action) -> (Action, Action) {
        let label = t.labels[env];
        let executed = if t.rng.random::<f32>() < expert_share(t) {
            label
        } else {
            sampled
        };
        (executed, label)
    }

    fn learn(
        &self,
        t: &mut Trainer<E>,
        _advantages: &[f32],
        returns: &[f32],
        m: &mut UpdateMetrics,
    ) {
        let weights = weights(t);
        let value_coef = t.config.imitation.value_coef;
        let [cross_entropy, value_loss, accuracy, grad_norm] = t.epochs(|t, envs| {
            let (hidden, index) = t.hidden_sequences(envs);
            let logits = t.model.heads(hidden.clone()).logits;
            let actions = gather(&t.rollout.actions, &index);
            let (ce_loss, ce, acc) = bc_loss(logits, &actions, &gather(&weights, &index));
            let (total, value) = if value_coef > 0.0 {
                let (v, value) = t.critic_loss(hidden, &index, returns);
                (ce_loss + v * value_coef, value)
            } else {
                (ce_loss, 0.0)
            };
            let norm = t.gradient_step(total);
            [ce, value, acc, norm]
        });
        ImitationStats {
            cross_entropy,
            value_loss,
            accuracy,
            grad_norm,
        }
        .write_into(m);
    }
}

/// The share of executed actions that are the expert's in this update: 1 at the start, falling
/// linearly to `imitation.expert_share_end` at `imitation.env_steps`.
fn expert_share<E: VecEnv>(t: &Trainer<E>) -> f32 {
    let i = &t.config.imitation;
    let progress = t.env_steps as f32 / i.env_steps.max(1) as f32;
    1.0 - (1.0 - i.expert_share_end) * progress.min(1.0)
}

/// Per rollout sample, its weight: `visible_weight` where the image's target-object channel is
/// not empty, times `stop_weight` where the label is STOP.
fn weights<E: VecEnv>(t: &Trainer<E>) -> Vec<f32> {
    let (i, net) = (&t.config.imitation, &t.config.net);
    let plane = net.image_height * net.image_width;
    let image_len = net.image_len();
    let stop = Action::Stop.index() as i64;
    let r = &t.rollout;
    (0..r.actions.len())
        .map(|k| {
            let object = &r.obs.image[k * image_len + plane..k * image_len + 2 * plane];
            let visible = object.iter().any(|&v| v > 0.0);
            let w = if visible { i.visible_weight } else { 1.0 };
            w * if r.actions[k] == stop {
                i.stop_weight
            } else {
                1.0
            }
        })
        .collect()
}

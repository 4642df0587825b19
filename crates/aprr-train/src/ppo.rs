//! The PPO update, in CleanRL's order (`ppo_atari_lstm.py`): the rollout and its GAE advantages
//! come from the trainer; here, `epochs` passes over minibatches of whole environment sequences
//! (the LSTM re-run from the rollout's initial state, zeroed at episode starts), each with
//! advantages normalised per minibatch, the clipped surrogate + value + entropy loss, global-norm
//! clipping and an Adam step; with `ppo.target_kl`, no further epoch once an epoch's last
//! minibatch moved the policy farther than that (CleanRL's `target_kl`).

use crate::error::TrainResult;
use crate::ppo_loss::{LossCoefficients, LossTargets, normalize_advantages, ppo_loss_of_log_probs};
use crate::rollout::gather;
use crate::trainer::Trainer;
use crate::training_phase::TrainingPhase;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::VecEnv;
use aprr_policy::burn::prelude::*;
use aprr_policy::burn::tensor::activation::log_softmax;
use aprr_policy::{MIN_PROB, PolicyStep, gated_distribution, gated_distribution_tensor};

/// PPO on the task's reward.
pub(crate) struct Ppo;

/// The means over an update's minibatches.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PpoStats {
    /// Clipped surrogate loss.
    pub policy_loss: f32,
    /// Value loss.
    pub value_loss: f32,
    /// Policy entropy (nats).
    pub entropy: f32,
    /// Approximate KL between the rollout's policy and the updated one.
    pub approx_kl: f32,
    /// Fraction of clipped ratios.
    pub clipfrac: f32,
    /// Global gradient norm before clipping.
    pub grad_norm: f32,
}

impl PpoStats {
    fn from_means(m: [f32; 6]) -> Self {
        let [
            policy_loss,
            value_loss,
            entropy,
            approx_kl,
            clipfrac,
            grad_norm,
        ] = m;
        Self {
            policy_loss,
            value_loss,
            entropy,
            approx_kl,
            clipfrac,
            grad_norm,
        }
    }

    fn write_into(self, m: &mut UpdateMetrics) {
        m.policy_loss = self.policy_loss;
        m.value_loss = self.value_loss;
        m.entropy = self.entropy;
        m.approx_kl = self.approx_kl;
        m.clipfrac = self.clipfrac;
        m.grad_norm = self.grad_norm;
    }
}

/// The distribution PPO's rollouts sample from: the actor's `probs`, or with
/// `ppo.stop_by_head` their gate by the STOP head's probability `stop` (A_rl).
pub(crate) fn ppo_distribution<E: VecEnv>(
    t: &Trainer<E>,
    probs: [f32; 4],
    stop: Option<f32>,
) -> [f32; 4] {
    if t.config.ppo.stop_by_head {
        gated_distribution(&probs, stop)
    } else {
        probs
    }
}

/// The log-probabilities `[b, 4]` of the policy PPO trains, from the actor's `logits` of the
/// rollout samples `index`: their log-softmax, or with `ppo.stop_by_head` the log of their gate
/// by the rollout's STOP-head probabilities (held fixed: PPO does not train the head).
fn log_probs<E: VecEnv>(t: &Trainer<E>, logits: Tensor<2>, index: &[usize]) -> Tensor<2> {
    if t.config.ppo.stop_by_head {
        let q = gather(&t.rollout.stop_prob, index);
        gated_distribution_tensor(logits, Some(&q))
            .clamp_min(MIN_PROB)
            .log()
    } else {
        log_softmax(logits, 1)
    }
}

impl<E: VecEnv> TrainingPhase<E> for Ppo {
    fn name(&self) -> &'static str {
        "ppo"
    }

    fn label_step(&self, t: &mut Trainer<E>, out: &PolicyStep) -> TrainResult<()> {
        if t.config.ppo.stop_by_head {
            t.rollout.stop_prob.extend_from_slice(&out.stop);
        }
        Ok(())
    }

    fn distribution(&self, t: &Trainer<E>, probs: [f32; 4], stop: Option<f32>) -> [f32; 4] {
        ppo_distribution(t, probs, stop)
    }

    fn learn(
        &self,
        t: &mut Trainer<E>,
        advantages: &[f32],
        returns: &[f32],
        m: &mut UpdateMetrics,
    ) {
        let (p, normalize) = (&t.config.ppo, t.config.ppo.normalize_advantages);
        let coefficients = LossCoefficients::of(p);
        let target_kl = p.target_kl;
        let means = t.epochs_until(
            |t, envs| {
                // Forward: the minibatch's sequences from the rollout's initial LSTM state.
                let (out, index) = t.forward_sequences(envs);
                // Advantages, normalised per minibatch.
                let mut adv = gather(advantages, &index);
                if normalize {
                    normalize_advantages(&mut adv);
                }
                // Losses: clipped surrogate, (clipped) value, entropy bonus.
                let r = &t.rollout;
                let (actions, old_logp) = (gather(&r.actions, &index), gather(&r.logp, &index));
                let (old_values, returns) = (gather(&r.values, &index), gather(returns, &index));
                let targets = LossTargets {
                    actions: &actions,
                    old_logp: &old_logp,
                    old_values: &old_values,
                    advantages: &adv,
                    returns: &returns,
                };
                let logp_all = log_probs(t, out.logits, &index);
                let loss = ppo_loss_of_log_probs(logp_all, out.values, &targets, &coefficients);
                // Backward, global-norm clip, Adam step.
                let norm = t.gradient_step(loss.total.clone());
                [
                    loss.policy,
                    loss.value,
                    loss.entropy,
                    loss.approx_kl,
                    loss.clipfrac,
                    norm,
                ]
            },
            |last| target_kl > 0.0 && last[3] > target_kl,
        );
        PpoStats::from_means(means).write_into(m);
    }
}

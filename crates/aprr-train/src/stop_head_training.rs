//! Training the separate STOP head alone (ours): the frozen policy drives with its own moves and
//! never STOPs; every rollout step is labelled by the simulator's success check; the update is
//! the weighted binary cross-entropy of the head on the trunk's (detached) features and hidden
//! states. Each update also scores the head's probabilities from before it (on steps it has not
//! learnt from): precision and recall at 0.5.

use crate::error::{TrainError, TrainResult};
use crate::ppo_loss::stop_head_loss;
use crate::rollout::gather;
use crate::trainer::Trainer;
use crate::training_phase::TrainingPhase;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::VecEnv;
use aprr_policy::burn::prelude::*;
use aprr_policy::{ActionSelection, PolicyStep, int_tensor};

/// The STOP head on the simulator's success check.
pub(crate) struct StopHeadTraining;

/// An update's statistics.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StopHeadStats {
    /// The weighted binary cross-entropy (mean over minibatches).
    pub loss: f32,
    /// Global gradient norm before clipping (mean over minibatches).
    pub grad_norm: f32,
    /// Share of the rollout's steps where a STOP would succeed.
    pub positives: f32,
    /// Of the steps where the head gave >= 0.5, the share where a STOP would succeed (NaN when
    /// none).
    pub precision: f32,
    /// Of the steps where a STOP would succeed, the share where the head gave >= 0.5 (NaN when
    /// none).
    pub recall: f32,
}

impl StopHeadStats {
    fn write_into(self, m: &mut UpdateMetrics) {
        m.stop_loss = self.loss;
        m.grad_norm = self.grad_norm;
        m.stop_positives = self.positives;
        m.stop_precision = self.precision;
        m.stop_recall = self.recall;
    }
}

impl<E: VecEnv> TrainingPhase<E> for StopHeadTraining {
    fn name(&self) -> &'static str {
        "stop-head"
    }

    fn selection(&self) -> ActionSelection {
        ActionSelection::NeverStop
    }

    /// Stores the head's probabilities and the simulator's success check of the observations.
    fn label_step(&self, t: &mut Trainer<E>, out: &PolicyStep) -> TrainResult<()> {
        if !t.envs.stop_successes(&mut t.successes) {
            return Err(TrainError::Config {
                field: "stop_head.env_steps".into(),
                message: "STOP-head training needs a task that can tell where a STOP succeeds"
                    .into(),
            });
        }
        let r = &mut t.rollout;
        r.stop_success
            .extend(t.successes.iter().map(|&s| if s { 1.0 } else { 0.0 }));
        r.stop_prob.extend_from_slice(&out.stop);
        Ok(())
    }

    fn learn(
        &self,
        t: &mut Trainer<E>,
        _advantages: &[f32],
        _returns: &[f32],
        m: &mut UpdateMetrics,
    ) {
        let w = t.config.stop_head.positive_weight;
        let weights: Vec<f32> = t
            .rollout
            .stop_success
            .iter()
            .map(|&y| if y > 0.5 { w } else { 1.0 })
            .collect();
        // The frozen trunk runs once per rollout, without autodiff (its graph would never be
        // consumed); row k of its outputs is rollout sample k (all environments, time-major).
        let inference = Device::flex();
        let frozen = t.model.valid().to_device(&inference);
        let all: Vec<usize> = (0..t.rollout.envs).collect();
        let (_, features, hidden, _) = t.sequences_of(&frozen, &inference, &all);
        let to_learner = |x: Tensor<2>| Tensor::<2>::from_data(x.into_data(), &t.device);
        let (features, hidden) = (to_learner(features), to_learner(hidden));
        let [loss, grad_norm] = t.epochs(|t, envs| {
            let net = &t.config.net;
            let (obs, index) = t.rollout.subset(net, envs);
            let k: Vec<i64> = index.iter().map(|&k| k as i64).collect();
            let rows = int_tensor(&k, [k.len()], &t.device);
            let (f, h) = (
                features.clone().select(0, rows.clone()),
                hidden.clone().select(0, rows),
            );
            let Some(logits) = t.model.stop_logits(net, &obs, f, h, &t.device) else {
                return [0.0; 2];
            };
            let labels = gather(&t.rollout.stop_success, &index);
            let (loss, value) = stop_head_loss(logits, &labels, &gather(&weights, &index));
            let norm = t.gradient_step(loss);
            [value, norm]
        });
        let [positives, precision, recall] = scores(&t.rollout.stop_success, &t.rollout.stop_prob);
        StopHeadStats {
            loss,
            grad_norm,
            positives,
            precision,
            recall,
        }
        .write_into(m);
    }
}

/// [share of steps where a STOP would succeed, precision, recall] of the head's probabilities
/// `probs` at 0.5 against `labels` (NaN for an empty ratio).
fn scores(labels: &[f32], probs: &[f32]) -> [f32; 3] {
    let pairs = || labels.iter().zip(probs);
    let count = |f: &dyn Fn(bool, bool) -> bool| {
        pairs().filter(|&(&y, &p)| f(y > 0.5, p >= 0.5)).count() as f32
    };
    let positives = count(&|y, _| y);
    let predicted = count(&|_, p| p);
    let hits = count(&|y, p| y && p);
    [
        positives / labels.len() as f32,
        hits / predicted,
        hits / positives,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scores_count_by_hand() {
        // Labels 1 1 0 0, probabilities 0.9 0.2 0.6 0.1: one hit of two predicted, of two
        // positives.
        let s = scores(&[1.0, 1.0, 0.0, 0.0], &[0.9, 0.2, 0.6, 0.1]);
        assert_eq!(s, [0.5, 0.5, 0.5]);
        let none = scores(&[0.0, 0.0], &[0.1, 0.2]);
        assert!(none[1].is_nan() && none[2].is_nan() && none[0] == 0.0);
    }
}

//! The PPO losses (CleanRL's `ppo_atari_lstm.py`; habitat-baselines' clipped value loss):
//! clipped surrogate, value loss, entropy bonus, and the diagnostics approx_kl and clipfrac;
//! beside them the behaviour-cloning losses and the STOP head's binary cross-entropy.

use aprr_policy::burn::prelude::*;
use aprr_policy::burn::tensor::activation::{log_sigmoid, log_softmax};
use aprr_policy::{float_tensor, int_tensor};

/// Coefficients of the loss (TASK.md section 7).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossCoefficients {
    /// Surrogate (and value) clip range (0.2).
    pub clip: f32,
    /// Value loss coefficient (0.5).
    pub value: f32,
    /// Entropy coefficient (0.001).
    pub entropy: f32,
    /// Clip the value loss around the rollout's values (habitat-baselines: on).
    pub clip_value: bool,
}

impl LossCoefficients {
    /// The coefficients of a run's `[ppo]` section.
    pub fn of(p: &crate::train_config::PpoConfig) -> Self {
        Self {
            clip: p.clip,
            value: p.value_coef,
            entropy: p.entropy_coef,
            clip_value: p.clip_value_loss,
        }
    }
}

/// What the learner stored for a minibatch of `b` samples.
#[derive(Clone, Copy, Debug)]
pub struct LossTargets<'a> {
    /// Actions taken `[b]`.
    pub actions: &'a [i64],
    /// Their log-probabilities under the rollout policy `[b]`.
    pub old_logp: &'a [f32],
    /// The rollout's values `[b]`.
    pub old_values: &'a [f32],
    /// Advantages `[b]` (normalised by the caller when wanted).
    pub advantages: &'a [f32],
    /// Returns `[b]`.
    pub returns: &'a [f32],
}

/// The loss to minimise and its parts.
#[derive(Clone, Debug)]
pub struct PpoLoss {
    /// `policy - entropy_coef * entropy + value_coef * value`, a scalar `[1]`.
    pub total: Tensor<1>,
    /// Clipped surrogate loss.
    pub policy: f32,
    /// Value loss (0.5 * squared error, clipped when asked).
    pub value: f32,
    /// Mean entropy of the new policy.
    pub entropy: f32,
    /// `mean((ratio - 1) - log ratio)` (Schulman's low-variance KL estimator).
    pub approx_kl: f32,
    /// Fraction of samples whose ratio left `[1 - clip, 1 + clip]`.
    pub clipfrac: f32,
}

/// The PPO loss of new `logits [b, 4]` and `values [b]` against `targets`.
pub fn ppo_loss(
    logits: Tensor<2>,
    values: Tensor<1>,
    targets: &LossTargets<'_>,
    c: &LossCoefficients,
) -> PpoLoss {
    ppo_loss_of_log_probs(log_softmax(logits, 1), values, targets, c)
}

/// The PPO loss of a policy given by its log-probabilities `logp_all [b, 4]` (APRR: the
/// mixture's, Eq. 5) and `values [b]` against `targets`.
pub fn ppo_loss_of_log_probs(
    logp_all: Tensor<2>,
    values: Tensor<1>,
    targets: &LossTargets<'_>,
    c: &LossCoefficients,
) -> PpoLoss {
    let device = logp_all.device();
    let b = targets.actions.len();
    let actions = int_tensor(targets.actions, [b, 1], &device);
    let logp = logp_all.clone().gather(1, actions).flatten::<1>(0, 1);
    let entropy = (logp_all.clone().exp() * logp_all).sum_dim(1).neg().mean();
    let log_ratio = logp - float_tensor(targets.old_logp, [b], &device);
    let ratio = log_ratio.clone().exp();
    let adv = float_tensor(targets.advantages, [b], &device);
    let pg1 = adv.clone().neg() * ratio.clone();
    let pg2 = adv.neg() * ratio.clone().clamp(1.0 - c.clip, 1.0 + c.clip);
    let policy = pg1.max_pair(pg2).mean();
    let returns = float_tensor(targets.returns, [b], &device);
    let unclipped = (values.clone() - returns.clone()).square();
    let value = if c.clip_value {
        let old = float_tensor(targets.old_values, [b], &device);
        let clipped = old.clone() + (values - old).clamp(-c.clip, c.clip);
        unclipped.max_pair((clipped - returns).square()).mean() * 0.5
    } else {
        unclipped.mean() * 0.5
    };
    let total = policy.clone() - entropy.clone() * c.entropy + value.clone() * c.value;
    let ratio_d = ratio.detach();
    let approx_kl = ((ratio_d.clone() - 1.0) - log_ratio.detach()).mean();
    let clipfrac = (ratio_d - 1.0).abs().greater_elem(c.clip).float().mean();
    PpoLoss {
        total,
        policy: scalar(policy),
        value: scalar(value),
        entropy: scalar(entropy),
        approx_kl: scalar(approx_kl),
        clipfrac: scalar(clipfrac),
    }
}

/// The behaviour-cloning loss of new `logits [b, 4]`: cross-entropy to the expert's `actions`,
/// each sample weighted by `weights [b]` (normalised by their sum). Returns (loss, its value,
/// accuracy of the most probable action, unweighted).
pub fn bc_loss(logits: Tensor<2>, actions: &[i64], weights: &[f32]) -> (Tensor<1>, f32, f32) {
    let device = logits.device();
    let b = actions.len();
    let logp_all = log_softmax(logits, 1);
    let a = int_tensor(actions, [b, 1], &device);
    let total: f32 = weights.iter().sum();
    let w: Vec<f32> = weights.iter().map(|x| x / total).collect();
    let picked = logp_all.clone().gather(1, a.clone()).flatten::<1>(0, 1);
    let ce = (picked * float_tensor(&w, [b], &device)).sum().neg();
    let best = logp_all.detach().argmax(1);
    let accuracy = best.equal(a).float().mean();
    let value = scalar(ce.clone());
    (ce, value, scalar(accuracy))
}

/// The STOP head's loss: binary cross-entropy of `logits [b]` (log-odds that a STOP succeeds)
/// against `labels [b]` of 0/1, weighted by `weights [b]` (normalised to sum 1). Returns the
/// loss and its value.
pub fn stop_head_loss(logits: Tensor<1>, labels: &[f32], weights: &[f32]) -> (Tensor<1>, f32) {
    let device = logits.device();
    let b = labels.len();
    let total: f32 = weights.iter().sum();
    let w: Vec<f32> = weights.iter().map(|x| x / total).collect();
    let y = float_tensor(labels, [b], &device);
    let log_p = log_sigmoid(logits.clone());
    let log_not_p = log_sigmoid(logits.neg());
    let ce = (y.clone() * log_p + (y.neg() + 1.0) * log_not_p) * float_tensor(&w, [b], &device);
    let loss = ce.sum().neg();
    let value = scalar(loss.clone());
    (loss, value)
}

/// The critic's loss during behaviour cloning: `0.5 * mean((values - returns)^2)` of
/// `values [b]` against the executed actions' `returns [b]`.
pub fn value_regression(values: Tensor<1>, returns: &[f32]) -> Tensor<1> {
    let device = values.device();
    let r = float_tensor(returns, [returns.len()], &device);
    (values - r).square().mean() * 0.5
}

/// Normalises advantages to zero mean and unit standard deviation (CleanRL's `norm_adv`).
pub fn normalize_advantages(adv: &mut [f32]) {
    let n = adv.len() as f32;
    let mean = adv.iter().sum::<f32>() / n;
    let var = adv.iter().map(|a| (a - mean).powi(2)).sum::<f32>() / (n - 1.0).max(1.0);
    let std = var.sqrt() + 1e-8;
    adv.iter_mut().for_each(|a| *a = (*a - mean) / std);
}

fn scalar(t: Tensor<1>) -> f32 {
    t.into_scalar::<f32>()
}

#[cfg(test)]
mod tests {
    use super::*;

    const C: LossCoefficients = LossCoefficients {
        clip: 0.2,
        value: 0.5,
        entropy: 0.01,
        clip_value: true,
    };

    /// Two samples with uniform new logits over 4 actions: logp = ln 0.25 for both, entropy ln 4.
    fn run(
        old_logp: [f32; 2],
        adv: [f32; 2],
        values: [f32; 2],
        old_v: [f32; 2],
        ret: [f32; 2],
    ) -> PpoLoss {
        let device = Device::flex();
        let logits = Tensor::<2>::zeros([2, 4], &device);
        let values = float_tensor(&values, [2], &device);
        let targets = LossTargets {
            actions: &[1, 3],
            old_logp: &old_logp,
            old_values: &old_v,
            advantages: &adv,
            returns: &ret,
        };
        ppo_loss(logits, values, &targets, &C)
    }

    #[test]
    fn unchanged_policy_gives_minus_mean_advantage() {
        let l = 0.25f32.ln();
        let loss = run([l, l], [1.0, -3.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]);
        // ratio 1: surrogate -mean(adv) = 1; kl 0; nothing clipped.
        assert!((loss.policy - 1.0).abs() < 1e-5, "{loss:?}");
        assert!(loss.approx_kl.abs() < 1e-6 && loss.clipfrac == 0.0);
        assert!((loss.entropy - 4f32.ln()).abs() < 1e-5);
    }

    #[test]
    fn clipping_of_the_ratio() {
        // old logp = ln 0.125: ratio 2 for both. adv +1: min(2, 1.2) * 1 -> loss -1.2;
        // adv -1: max(-2*-1, -1.2*-1) -> loss 2 (the pessimistic side is not clipped).
        let l = 0.125f32.ln();
        let loss = run([l, l], [1.0, -1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]);
        assert!((loss.policy - (-1.2 + 2.0) / 2.0).abs() < 1e-5, "{loss:?}");
        assert_eq!(loss.clipfrac, 1.0);
        // approx_kl = (2 - 1) - ln 2
        assert!((loss.approx_kl - (1.0 - 2f32.ln())).abs() < 1e-5);
    }

    #[test]
    fn value_loss_clipped_and_total() {
        let l = 0.25f32.ln();
        // v = 1, old v = 0, return 2: unclipped (1-2)^2 = 1; clipped v = 0.2 -> (0.2-2)^2 = 3.24;
        // max = 3.24. Second sample: v = 0, old 0, return 0 -> 0. Loss 0.5 * mean = 0.81.
        let loss = run([l, l], [0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [2.0, 0.0]);
        assert!((loss.value - 0.81).abs() < 1e-5, "{loss:?}");
        let total = loss.total.into_scalar::<f32>();
        let expected = loss.policy - 0.01 * 4f32.ln() + 0.5 * 0.81;
        assert!((total - expected).abs() < 1e-5);
    }

    #[test]
    fn behaviour_cloning_loss_by_hand() {
        // Uniform logits: cross-entropy ln 4 whatever the actions.
        let device = Device::flex();
        let (_, ce, _) = bc_loss(Tensor::<2>::zeros([2, 4], &device), &[0, 2], &[1.0, 1.0]);
        assert!((ce - 4f32.ln()).abs() < 1e-5);
        // Confident logits on the right actions: accuracy 1, cross-entropy near 0.
        let logits = float_tensor(&[9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 9.0, 0.0], [2, 4], &device);
        let (_, ce, acc) = bc_loss(logits.clone(), &[0, 2], &[1.0, 1.0]);
        assert!(ce < 1e-3 && acc == 1.0, "{ce} {acc}");
        let (_, _, acc) = bc_loss(logits.clone(), &[0, 1], &[1.0, 1.0]);
        assert_eq!(acc, 0.5);
        // Sample 1 (label 1: logp = 0 - ln(e^9 + 3) = -(9 + ln(1 + 3e^-9))) weighted 3:1 over
        // sample 0 (right, logp ~ 0): ce = 0.75 * (9.0000004) + 0.25 * ~0.
        let (_, ce, _) = bc_loss(logits, &[0, 1], &[1.0, 3.0]);
        let l0 = (1.0f32 + 3.0 * (-9.0f32).exp()).ln();
        let l1 = 9.0 + l0;
        assert!((ce - (0.25 * l0 + 0.75 * l1)).abs() < 1e-4, "{ce}");
    }

    #[test]
    fn stop_head_loss_by_hand() {
        let device = Device::flex();
        // Logit 0: ln 2 for either label.
        let (_, l) = stop_head_loss(Tensor::<1>::zeros([2], &device), &[1.0, 0.0], &[1.0, 1.0]);
        assert!((l - std::f32::consts::LN_2).abs() < 1e-6);
        // Logit ln 3 (p = 0.75): -ln 0.75 for a success, -ln 0.25 for a failure, weighted 1 : 3.
        let z = float_tensor(&[3f32.ln(), 3f32.ln()], [2], &device);
        let (_, l) = stop_head_loss(z, &[1.0, 0.0], &[1.0, 3.0]);
        let want = -(0.25 * 0.75f32.ln() + 0.75 * 0.25f32.ln());
        assert!((l - want).abs() < 1e-5, "{l} vs {want}");
    }

    #[test]
    fn value_regression_by_hand() {
        let device = Device::flex();
        let v = float_tensor(&[1.0, 3.0], [2], &device);
        // 0.5 * mean((1-0)^2, (3-1)^2) = 0.5 * 2.5
        let l = value_regression(v, &[0.0, 1.0]).into_scalar::<f32>();
        assert!((l - 1.25).abs() < 1e-6);
    }

    #[test]
    fn advantage_normalisation() {
        let mut a = [1.0, 2.0, 3.0];
        normalize_advantages(&mut a);
        assert!((a[0] + 1.0).abs() < 1e-5 && a[1].abs() < 1e-6 && (a[2] - 1.0).abs() < 1e-5);
    }
}

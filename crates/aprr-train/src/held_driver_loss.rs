//! Stage 2 with a held driver (ours, an experiment: `decision.hold_steps` = K > 1). At every K-th
//! step of an episode one draw with probability lambda makes the Category Net the driver of the
//! next K steps, else the Rule Model, and each step's action is sampled from the driver's
//! distribution alone (in marginal, A_final of Eq. 5 at the draw's lambda). What the Decision Net
//! chose is the draw, so PPO's policy terms are those of the draws: log lambda when the
//! Category Net was drawn, log (1 - lambda) when the Rule Model was; the steps between draws
//! carry no choice of the Decision Net and feed its critic alone.

use crate::decision_trainer::MixtureBatch;
use crate::ppo_loss::{
    LossCoefficients, LossTargets, PpoLoss, ppo_loss_of_log_probs, value_regression,
};
use crate::rollout::gather;
use aprr_policy::burn::prelude::*;
use aprr_policy::burn::tensor::activation::sigmoid;
use aprr_policy::{DecisionNet, MIN_PROB, int_tensor};

/// The draw's choice index in PPO's actions: the Rule Model drawn.
pub(crate) const RULE_DRAWN: i64 = 0;
/// The draw's choice index in PPO's actions: the Category Net drawn.
pub(crate) const RL_DRAWN: i64 = 1;

/// `[log (1 - lambda), log lambda]` per row of `lambda [b]`, floored at [`MIN_PROB`] as the
/// rollout's log-probabilities are.
pub(crate) fn draw_log_probs(lambda: Tensor<1>) -> Tensor<2> {
    let rl = lambda
        .clone()
        .clamp_min(MIN_PROB)
        .log()
        .unsqueeze_dim::<2>(1);
    let rule = (lambda.neg() + 1.0)
        .clamp_min(MIN_PROB)
        .log()
        .unsqueeze_dim::<2>(1);
    Tensor::cat(vec![rule, rl], 1)
}

/// The rollout's log-probability of a draw (`rl`: the Category Net drawn) under `lambda`.
pub(crate) fn draw_log_prob(lambda: f32, rl: bool) -> f32 {
    let p = if rl { lambda } else { 1.0 - lambda };
    p.max(MIN_PROB).ln()
}

/// PPO's loss of the Decision Net on `batch` with a held driver: the clipped surrogate, entropy
/// and diagnostics over the rows that are draws (`draws[k]`; their `targets.actions` are
/// [`RL_DRAWN`] or [`RULE_DRAWN`]), the value loss over every row. Returns the loss, the values
/// and lambda's logits of every row.
pub(crate) fn held_driver_ppo_loss(
    decision: &DecisionNet,
    batch: &MixtureBatch<'_>,
    draws: &[bool],
    c: &LossCoefficients,
    device: &Device,
) -> (PpoLoss, Tensor<1>, Tensor<1>) {
    let out = decision.forward(batch.inputs, batch.width, device);
    let t = &batch.targets;
    let value = value_regression(out.values.clone(), t.returns);
    let rows: Vec<usize> = (0..draws.len()).filter(|&k| draws[k]).collect();
    let mut loss = if rows.is_empty() {
        PpoLoss {
            total: value.clone() * c.value,
            policy: 0.0,
            value: 0.0,
            entropy: 0.0,
            approx_kl: 0.0,
            clipfrac: 0.0,
        }
    } else {
        let ids: Vec<i64> = rows.iter().map(|&k| k as i64).collect();
        let ids = int_tensor(&ids, [rows.len()], device);
        let lambda = sigmoid(out.lambda_logits.clone().select(0, ids.clone()));
        let (actions, old_logp) = (gather(t.actions, &rows), gather(t.old_logp, &rows));
        let (old_values, advantages) = (gather(t.old_values, &rows), gather(t.advantages, &rows));
        let returns = gather(t.returns, &rows);
        let targets = LossTargets {
            actions: &actions,
            old_logp: &old_logp,
            old_values: &old_values,
            advantages: &advantages,
            returns: &returns,
        };
        let policy_only = LossCoefficients { value: 0.0, ..*c };
        let values = out.values.clone().select(0, ids);
        let mut l = ppo_loss_of_log_probs(draw_log_probs(lambda), values, &targets, &policy_only);
        l.total = l.total + value.clone() * c.value;
        l
    };
    loss.value = value.into_scalar::<f32>();
    (loss, out.values, out.lambda_logits)
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_policy::{DecisionConfig, float_tensor, to_vec};

    /// d log lambda / d logit = 1 - lambda and d log (1 - lambda) / d logit = -lambda, by hand at
    /// logit 0 (lambda 0.5: +0.5 and -0.5) and at logit ln 3 (lambda 0.75: +0.25, -0.75).
    #[test]
    fn the_draws_log_probabilities_and_their_gradients_are_hand_computed() {
        let device = Device::flex().autodiff();
        let logits = float_tensor(&[0.0, 3f32.ln()], [2], &device).require_grad();
        let v = to_vec(draw_log_probs(sigmoid(logits.clone())));
        let want = [0.5f32.ln(), 0.5f32.ln(), 0.25f32.ln(), 0.75f32.ln()];
        for (a, b) in v.iter().zip(want) {
            assert!((a - b).abs() < 1e-6, "{v:?}");
        }
        assert!((draw_log_prob(0.75, true) - 0.75f32.ln()).abs() < 1e-7);
        assert!((draw_log_prob(0.75, false) - 0.25f32.ln()).abs() < 1e-7);
        for (column, want) in [(RL_DRAWN, [0.5, 0.25]), (RULE_DRAWN, [-0.5, -0.75])] {
            let ids = int_tensor(&[column, column], [2, 1], &device);
            let logp = draw_log_probs(sigmoid(logits.clone()));
            let picked = logp.gather(1, ids).sum();
            let g = to_vec(logits.grad(&picked.backward()).unwrap());
            for (a, b) in g.iter().zip(want) {
                assert!((a - b).abs() < 1e-5, "column {column}: {g:?}");
            }
        }
    }

    /// Rows between draws are not in the surrogate: their advantages leave the policy loss as it
    /// was, while a draw's advantage sets it (at ratio 1, minus the mean draw advantage).
    #[test]
    fn only_the_draws_steer_lambda() {
        let config = DecisionConfig {
            hidden: 8,
            map_stats: false,
            ..DecisionConfig::default()
        };
        let device = Device::flex().autodiff();
        let net = DecisionNet::seeded(&config, 1, &device, 3);
        let width = config.input_len(1);
        let inputs: Vec<f32> = (0..2 * width).map(|k| (k as f32 * 0.37).sin()).collect();
        let a = [0.25f32; 8];
        let c = LossCoefficients {
            clip: 0.2,
            value: 0.5,
            entropy: 0.0,
            clip_value: false,
        };
        let policy_with = |advantages: [f32; 2]| {
            let old = to_vec(sigmoid(net.forward(&inputs, width, &device).lambda_logits));
            let old_logp = [draw_log_prob(old[0], true), 0.0];
            let batch = MixtureBatch {
                inputs: &inputs,
                width,
                a_rl: &a,
                a_rule: &a,
                targets: LossTargets {
                    actions: &[RL_DRAWN, RULE_DRAWN],
                    old_logp: &old_logp,
                    old_values: &[0.0, 0.0],
                    advantages: &advantages,
                    returns: &[0.0, 0.0],
                },
            };
            held_driver_ppo_loss(&net, &batch, &[true, false], &c, &device)
                .0
                .policy
        };
        let (p1, p2) = (policy_with([1.0, 5.0]), policy_with([1.0, -9.0]));
        assert_eq!(p1, p2, "the row between draws entered the surrogate");
        let p3 = policy_with([-1.0, 5.0]);
        assert!(
            (p1 + 1.0).abs() < 1e-5 && (p3 - 1.0).abs() < 1e-5,
            "{p1} {p3}"
        );
    }
}

//! Stage 2's diagnostics (ours, logged per update in `metrics.jsonl`; they read the rollout and
//! the Decision Net, never steer them): PPO's gradient on lambda's mean and along
//! state-dependent shifts of it, with z scores over blocks of steps (`lambda_gradient.rs`), and
//! the signal-to-noise ratio of the gradient on all of the Decision Net's weights
//! (`gradient_snr.rs`).

use crate::decision_trainer::{DecisionTrainer, gather_rows};
use crate::gradient_snr::{flat_gradients, signal_to_noise};
use crate::held_driver_loss::{RL_DRAWN, draw_log_probs};
use crate::lambda_gradient::{
    GRADIENT_BLOCK_STEPS, LambdaSamples, draw_score, lambda_gradient, mixture_score, scores_along,
};
use crate::ppo_loss::normalize_advantages;
use crate::rollout::gather;
use crate::update_metrics::UpdateMetrics;
use aprr_policy::burn::optim::GradientsParams;
use aprr_policy::burn::tensor::activation::sigmoid;
use aprr_policy::{float_tensor, int_tensor, mixture_log_probs};

impl DecisionTrainer {
    /// The signal in PPO's gradient on lambda, on the advantages as PPO will see them: along
    /// lambda's mean and along shifts that grow with F, D and the progress (each with its z),
    /// and over all of the Decision Net's weights (the signal-to-noise ratio).
    pub(crate) fn measure_lambda_gradient(&self, advantages: &[f32], m: &mut UpdateMetrics) {
        let mut adv = advantages.to_vec();
        if self.config.ppo.normalize_advantages {
            normalize_advantages(&mut adv);
        }
        let r = &self.roll;
        let (scores, active): (Vec<f32>, Vec<bool>) = (0..r.actions.len())
            .map(|i| {
                let l = r.lambdas[i];
                if r.draws.is_empty() {
                    let a = 4 * i + r.actions[i] as usize;
                    mixture_score(l, r.a_rl[a], r.a_rule[a])
                } else {
                    draw_score(l, r.drivers[i] == RL_DRAWN, r.draws[i])
                }
            })
            .unzip();
        let samples = LambdaSamples {
            advantages: &adv,
            scores: &scores,
            active: &active,
            envs: self.config.num_envs,
        };
        let g = lambda_gradient(&samples, GRADIENT_BLOCK_STEPS);
        (m.lambda_grad, m.lambda_grad_z, m.lambda_active) = (g.mean, g.z, g.active);
        let z_along = |column: usize| {
            let feature: Vec<f32> = r.inputs.chunks(self.width).map(|x| x[column]).collect();
            let along = scores_along(&scores, &feature);
            let s = LambdaSamples {
                scores: &along,
                ..samples
            };
            lambda_gradient(&s, GRADIENT_BLOCK_STEPS).z
        };
        // The Decision Net's inputs: h, A_rl, A_rule, F and D at the agent's cell, ..., progress.
        let at_agent = self.config.net.hidden + 2 * 4;
        if self.config.decision.map_stats {
            m.lambda_grad_z_visits = z_along(at_agent);
            m.lambda_grad_z_density = z_along(at_agent + 1);
        }
        m.lambda_grad_z_progress = z_along(self.width - 1);
        m.decision_grad_snr = signal_to_noise(&self.block_gradients(&adv));
    }

    /// PPO's surrogate gradient on the Decision Net's weights at the rollout's policy (ratio 1,
    /// `-sum A log pi / n` over the samples PPO learns from), one per block of
    /// [`GRADIENT_BLOCK_STEPS`] consecutive steps of one environment (`gradient_snr.rs`).
    fn block_gradients(&self, adv: &[f32]) -> Vec<Vec<f32>> {
        let (n, r, dev) = (self.config.num_envs, &self.roll, &self.device);
        let steps = r.actions.len() / n.max(1);
        let held = !r.draws.is_empty();
        let total = r.actions.len() as f32;
        let mut blocks = Vec::new();
        for e in 0..n {
            for start in (0..steps).step_by(GRADIENT_BLOCK_STEPS) {
                let end = (start + GRADIENT_BLOCK_STEPS).min(steps);
                let index: Vec<usize> = (start..end).map(|t| t * n + e).collect();
                let b = index.len();
                let weights: Vec<f32> = index
                    .iter()
                    .map(|&i| {
                        if held && !r.draws[i] {
                            0.0
                        } else {
                            -adv[i] / total
                        }
                    })
                    .collect();
                let inputs = gather_rows(&r.inputs, self.width, &index);
                let lambda = sigmoid(
                    self.decision
                        .forward(&inputs, self.width, dev)
                        .lambda_logits,
                );
                let logp_all = if held {
                    draw_log_probs(lambda)
                } else {
                    let a_rl = float_tensor(&gather_rows(&r.a_rl, 4, &index), [b, 4], dev);
                    let a_rule = float_tensor(&gather_rows(&r.a_rule, 4, &index), [b, 4], dev);
                    mixture_log_probs(lambda, a_rl, a_rule)
                };
                let choices = gather(if held { &r.drivers } else { &r.actions }, &index);
                let logp = logp_all.gather(1, int_tensor(&choices, [b, 1], dev));
                let loss = (logp.flatten::<1>(0, 1) * float_tensor(&weights, [b], dev)).sum();
                let grads = GradientsParams::from_grads(loss.backward(), &self.decision);
                blocks.push(flat_gradients(&self.decision, &grads));
            }
        }
        blocks
    }
}

//! The Decision Net fitted to branch points (ours, issue 18; `aprr fit-decision`): stage 2 on a
//! counterfactual signal instead of PPO's advantages. `aprr compare-drivers` copies Rule*'s
//! episode at a state and lets the Category Net drive the copy for a stretch: the stretch won
//! (turned a failure into a success), lost (the reverse) or changed nothing. The gradient of the
//! success rate with respect to lambda at that state is that difference, so lambda's logit is
//! fitted by a weighted logistic regression to say where the stretch wins: won points toward 1,
//! lost ones toward 0, unchanged ones toward 0 (the rules) with a small weight. Folds by episode
//! measure, on points the fit did not see, whether its lambda tells winning states from losing
//! ones better than a constant does.

use crate::grad_clip::clip_global_norm;
use crate::ppo_loss::stop_head_loss;
use aprr_policy::burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use aprr_policy::burn::prelude::*;
use aprr_policy::burn::tensor::activation::sigmoid;
use aprr_policy::{DecisionConfig, DecisionNet, to_vec};
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// One branch point as the fit sees it.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchSample {
    /// Its episode (a fold keeps an episode's points together).
    pub episode: u32,
    /// The Decision Net's input there.
    pub input: Vec<f32>,
    /// +1: the Category Net's stretch turned a failure into a success; -1: the reverse; 0: the
    /// same outcome.
    pub turned: i8,
}

/// The fit's parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchFitConfig {
    /// Passes over the samples.
    pub epochs: usize,
    /// Adam's learning rate.
    pub lr: f64,
    /// Samples per gradient step.
    pub batch: usize,
    /// The weight of a point whose stretch changed nothing (label 0: the rules), against 1 for
    /// a point it turned.
    pub tie_weight: f32,
    /// Folds by episode for the held-out scores (0: none).
    pub folds: usize,
    /// Seed of the network's weights and of the shuffles.
    pub seed: u64,
    /// Gradient-norm clip.
    pub max_grad_norm: f32,
}

impl Default for BranchFitConfig {
    fn default() -> Self {
        Self {
            epochs: 60,
            lr: 1e-3,
            batch: 128,
            tie_weight: 0.05,
            folds: 5,
            seed: 0,
            max_grad_norm: 0.5,
        }
    }
}

/// What a fitted lambda does on held-out points.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct HeldOut {
    /// Points scored, and the turned ones among them.
    pub points: usize,
    /// Points the stretch turned (won or lost).
    pub turned: usize,
    /// Mean cross-entropy on the turned points: the fit's lambda.
    pub log_loss: f64,
    /// The same for the training folds' share of wins among their turned points (a constant).
    pub log_loss_constant: f64,
    /// Net wins per point of drawing the Category Net with the fit's probability lambda:
    /// mean(lambda * turned).
    pub gain: f64,
    /// The same for a constant lambda equal to the fit's mean here: what the fit's state
    /// dependence adds is `gain - gain_constant`.
    pub gain_constant: f64,
    /// Net wins per point of a stretch wherever the fit's lambda is at least 0.5, and the
    /// number of such points.
    pub gain_above_half: f64,
    /// Points where the fit's lambda is at least 0.5.
    pub above_half: usize,
}

/// `samples`' labels (1 won, 0 otherwise) and weights (1 turned, `tie_weight` otherwise).
fn labels(samples: &[&BranchSample], tie_weight: f32) -> (Vec<f32>, Vec<f32>) {
    samples
        .iter()
        .map(|s| match s.turned {
            1 => (1.0, 1.0),
            -1 => (0.0, 1.0),
            _ => (0.0, tie_weight),
        })
        .unzip()
}

/// The Decision Net fitted to `samples` (inputs of width `config.input_len(policy_hidden)`).
pub fn fit_branches(
    samples: &[&BranchSample],
    decision: &DecisionConfig,
    policy_hidden: usize,
    fit: &BranchFitConfig,
) -> DecisionNet {
    let device = Device::flex().autodiff();
    let width = decision.input_len(policy_hidden);
    let mut net = DecisionNet::seeded(decision, policy_hidden, &device, fit.seed);
    let mut adam: ModuleOptimizer = AdamConfig::new().init();
    let mut rng = ChaCha8Rng::seed_from_u64(fit.seed ^ 0xb7a1);
    let (y, w) = labels(samples, fit.tie_weight);
    let mut order: Vec<usize> = (0..samples.len()).collect();
    for _ in 0..fit.epochs {
        order.shuffle(&mut rng);
        for batch in order.chunks(fit.batch.max(1)) {
            let inputs: Vec<f32> = batch
                .iter()
                .flat_map(|&k| samples[k].input.iter().copied())
                .collect();
            let pick = |v: &[f32]| batch.iter().map(|&k| v[k]).collect::<Vec<f32>>();
            let logits = net.forward(&inputs, width, &device).lambda_logits;
            let (loss, _) = stop_head_loss(logits, &pick(&y), &pick(&w));
            let mut grads = GradientsParams::from_grads(loss.backward(), &net);
            clip_global_norm(&net, &mut grads, fit.max_grad_norm);
            net = adam.step(fit.lr, net, grads);
        }
    }
    net.valid()
}

/// lambda of `net` at each of `samples`.
pub fn lambdas(net: &DecisionNet, samples: &[&BranchSample], width: usize) -> Vec<f32> {
    if samples.is_empty() {
        return Vec::new();
    }
    let device = Device::flex();
    let inputs: Vec<f32> = samples
        .iter()
        .flat_map(|s| s.input.iter().copied())
        .collect();
    to_vec(sigmoid(net.forward(&inputs, width, &device).lambda_logits))
}

/// The scores of lambdas `l` on `samples`, against a constant `win_share` (the training
/// points' share of wins among their turned ones).
pub fn held_out_scores(samples: &[&BranchSample], l: &[f32], win_share: f64) -> HeldOut {
    let n = samples.len().max(1) as f64;
    let bce = |p: f64, won: bool| {
        let p = p.clamp(1e-6, 1.0 - 1e-6);
        if won { -p.ln() } else { -(1.0 - p).ln() }
    };
    let turned: Vec<(f64, bool)> = samples
        .iter()
        .zip(l)
        .filter(|(s, _)| s.turned != 0)
        .map(|(s, &p)| (f64::from(p), s.turned > 0))
        .collect();
    let k = turned.len().max(1) as f64;
    let mean_l = l.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
    let net = samples.iter().map(|s| f64::from(s.turned)).sum::<f64>() / n;
    let above: Vec<f64> = samples
        .iter()
        .zip(l)
        .filter(|(_, p)| **p >= 0.5)
        .map(|(s, _)| f64::from(s.turned))
        .collect();
    HeldOut {
        points: samples.len(),
        turned: turned.len(),
        log_loss: turned.iter().map(|&(p, won)| bce(p, won)).sum::<f64>() / k,
        log_loss_constant: turned
            .iter()
            .map(|&(_, won)| bce(win_share, won))
            .sum::<f64>()
            / k,
        gain: samples
            .iter()
            .zip(l)
            .map(|(s, &p)| f64::from(p) * f64::from(s.turned))
            .sum::<f64>()
            / n,
        gain_constant: mean_l * net,
        gain_above_half: above.iter().sum::<f64>() / n,
        above_half: above.len(),
    }
}

/// Share of wins among the turned points of `samples` (0.5 when none turned).
pub fn win_share(samples: &[&BranchSample]) -> f64 {
    let won = samples.iter().filter(|s| s.turned > 0).count();
    let turned = samples.iter().filter(|s| s.turned != 0).count();
    if turned == 0 {
        0.5
    } else {
        won as f64 / turned as f64
    }
}

/// The held-out scores of `fit.folds` fits, each on the other folds' episodes (fold of an
/// episode: its id modulo the folds), summed over the folds as if one held-out set.
pub fn cross_validate(
    samples: &[BranchSample],
    decision: &DecisionConfig,
    policy_hidden: usize,
    fit: &BranchFitConfig,
) -> Vec<HeldOut> {
    let width = decision.input_len(policy_hidden);
    let folds = fit.folds as u32;
    (0..folds)
        .map(|f| {
            let (test, train): (Vec<&BranchSample>, Vec<&BranchSample>) =
                samples.iter().partition(|s| s.episode % folds == f);
            let net = fit_branches(&train, decision, policy_hidden, fit);
            let l = lambdas(&net, &test, width);
            held_out_scores(&test, &l, win_share(&train))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(episode: u32, x: f32, turned: i8, width: usize) -> BranchSample {
        let mut input = vec![0.0; width];
        input[0] = x;
        BranchSample {
            episode,
            input,
            turned,
        }
    }

    /// By hand: lambdas 0.8 at a won point, 0.2 at a lost one, 0.5 at an unchanged one; the
    /// training share of wins 0.5.
    #[test]
    fn held_out_scores_by_hand() {
        let s = [
            sample(0, 0.0, 1, 1),
            sample(0, 0.0, -1, 1),
            sample(0, 0.0, 0, 1),
        ];
        let r: Vec<&BranchSample> = s.iter().collect();
        let h = held_out_scores(&r, &[0.8, 0.2, 0.5], 0.5);
        assert_eq!((h.points, h.turned), (3, 2));
        assert!((h.log_loss - -(0.8f64.ln())).abs() < 1e-6, "{}", h.log_loss);
        assert!((h.log_loss_constant - std::f64::consts::LN_2).abs() < 1e-9);
        // (0.8 - 0.2 + 0) / 3, and the mean lambda 0.5 times the net 0.
        assert!((h.gain - 0.2).abs() < 1e-6, "{}", h.gain);
        assert_eq!(h.gain_constant, 0.0);
        // lambda >= 0.5 at the won point and the unchanged one: +1 over the 3 points.
        assert_eq!(h.above_half, 2);
        assert!((h.gain_above_half - 1.0 / 3.0).abs() < 1e-9);
    }

    /// Where the first input tells the stretch's wins from its losses, the fit finds it and
    /// beats the constant on held-out episodes; where the labels are noise, it does not.
    #[test]
    fn the_fit_finds_a_signal_where_there_is_one_and_none_where_there_is_none() {
        let decision = DecisionConfig {
            hidden: 16,
            map_stats: false,
            ..DecisionConfig::default()
        };
        let hidden = 4;
        let width = decision.input_len(hidden);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        use rand::Rng;
        let mut signal = Vec::new();
        let mut noise = Vec::new();
        for k in 0..600u32 {
            let x: f32 = rng.random_range(-1.0..1.0);
            let turned = if rng.random::<f32>() < 0.5 {
                0
            } else if x > 0.0 {
                1
            } else {
                -1
            };
            signal.push(sample(k / 3, x, turned, width));
            let coin = if turned == 0 {
                0
            } else {
                [1, -1][rng.random_range(0..2)]
            };
            noise.push(sample(k / 3, x, coin, width));
        }
        let fit = BranchFitConfig {
            epochs: 40,
            lr: 3e-3,
            ..BranchFitConfig::default()
        };
        let sum = |h: &[HeldOut]| {
            let g: f64 = h.iter().map(|h| h.gain - h.gain_constant).sum();
            let l: f64 = h.iter().map(|h| h.log_loss - h.log_loss_constant).sum();
            (g, l)
        };
        let (gain, loss) = sum(&cross_validate(&signal, &decision, hidden, &fit));
        assert!(
            gain > 0.1 && loss < -0.5,
            "signal: gain {gain}, loss {loss}"
        );
        let (gain, loss) = sum(&cross_validate(&noise, &decision, hidden, &fit));
        assert!(
            gain.abs() < 0.1 && loss > -0.1,
            "noise: gain {gain}, loss {loss}"
        );
    }
}

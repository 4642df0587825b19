//! How much of PPO's gradient on lambda is signal (ours, a diagnostic of stage 2, logged per
//! update in `metrics.jsonl`). Each sample's share of the surrogate's gradient, at the rollout's
//! own policy (ratio 1), with respect to a shift of lambda's logit shared by every sample:
//! `g = A s`, `s` the sample's score `d log pi / d logit`. With Eq. 5 at every step
//! ([`mixture_score`]) `s = (A_rl(a) - A_rule(a)) lambda (1 - lambda) / A_final(a)`, which is 0
//! wherever the Category Net and the Rule Model give the executed action the same probability;
//! with a held driver (`decision.hold_steps` > 1, [`draw_score`]) `s = d - lambda` at the draws
//! (`d` 1 when the Category Net drives) and 0 on the steps between. The mean of `g` says which
//! way PPO pushes lambda's mean; the mean over its standard error (z) says whether the rollout
//! could tell that direction from noise. Consecutive steps of one environment share their
//! advantages' future (GAE), so the error is taken over blocks of consecutive steps of one
//! environment (a cluster-robust standard error), not over samples.

/// The per-sample gradient's mean, its z score and the share of samples where lambda matters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct LambdaGradient {
    /// Mean over samples of `g` (positive: the advantages pay for a larger lambda).
    pub(crate) mean: f32,
    /// `mean` over its block standard error (0 when it cannot be estimated).
    pub(crate) z: f32,
    /// Share of samples where lambda matters (the `active` flags).
    pub(crate) active: f32,
}

/// The rollout's samples, time-major (`index = step * envs + env`).
#[derive(Clone, Copy)]
pub(crate) struct LambdaSamples<'a> {
    /// The advantages PPO uses (normalised over the rollout when PPO normalises them).
    pub(crate) advantages: &'a [f32],
    /// Per sample, `d log pi / d logit` of what was chosen, at the rollout's policy.
    pub(crate) scores: &'a [f32],
    /// Per sample, whether the choice depends on lambda.
    pub(crate) active: &'a [bool],
    pub(crate) envs: usize,
}

/// Eq. 5's score of an executed action the Category Net gives `p_rl` and the Rule Model `p_rule`
/// under `lambda`, and whether they differ by more than 0.05.
pub(crate) fn mixture_score(lambda: f32, p_rl: f32, p_rule: f32) -> (f32, bool) {
    let mixed = (lambda * p_rl + (1.0 - lambda) * p_rule).max(aprr_policy::MIN_PROB);
    let score = (p_rl - p_rule) * lambda * (1.0 - lambda) / mixed;
    (score, (p_rl - p_rule).abs() > 0.05)
}

/// A held driver's score: at a draw (`draw`) `1 - lambda` when the Category Net was drawn
/// (`rl`), `-lambda` when the Rule Model was; 0 (and inactive) between draws.
pub(crate) fn draw_score(lambda: f32, rl: bool, draw: bool) -> (f32, bool) {
    match (draw, rl) {
        (false, _) => (0.0, false),
        (true, true) => (1.0 - lambda, true),
        (true, false) => (-lambda, true),
    }
}

/// The scores of a shift of lambda's logit proportional to `feature` (one value per sample,
/// standardised over the samples): `score * (f - mean) / sd`, so [`lambda_gradient`] of them
/// says whether the advantages pay for making lambda depend on the feature. All 0 when the
/// feature does not vary.
pub(crate) fn scores_along(scores: &[f32], feature: &[f32]) -> Vec<f32> {
    let n = feature.len().max(1) as f64;
    let mean = feature.iter().map(|&f| f64::from(f)).sum::<f64>() / n;
    let var = feature
        .iter()
        .map(|&f| (f64::from(f) - mean).powi(2))
        .sum::<f64>()
        / n;
    let sd = var.sqrt();
    scores
        .iter()
        .zip(feature)
        .map(|(&s, &f)| {
            if sd > 0.0 {
                (f64::from(s) * (f64::from(f) - mean) / sd) as f32
            } else {
                0.0
            }
        })
        .collect()
}

/// Consecutive steps of one environment per block of the standard error (about twice GAE's
/// reach at gamma 0.99, lambda 0.95).
pub(crate) const GRADIENT_BLOCK_STEPS: usize = 32;

/// The gradient statistics of `s` with blocks of `block` steps.
pub(crate) fn lambda_gradient(s: &LambdaSamples<'_>, block: usize) -> LambdaGradient {
    let n = s.scores.len();
    if n == 0 || s.envs == 0 {
        return LambdaGradient::default();
    }
    let blocks_per_env = (n / s.envs).div_ceil(block.max(1));
    let (mut sums, mut sizes) = (
        vec![0.0f64; s.envs * blocks_per_env],
        vec![0.0f64; s.envs * blocks_per_env],
    );
    let mut total = 0.0f64;
    for i in 0..n {
        let g = f64::from(s.advantages[i] * s.scores[i]);
        let b = (i % s.envs) * blocks_per_env + (i / s.envs) / block.max(1);
        sums[b] += g;
        sizes[b] += 1.0;
        total += g;
    }
    let mean = total / n as f64;
    let used: Vec<(f64, f64)> = sums.into_iter().zip(sizes).filter(|p| p.1 > 0.0).collect();
    let k = used.len() as f64;
    let spread: f64 = used.iter().map(|(s, m)| (s - m * mean).powi(2)).sum();
    let se = (spread * k / (k - 1.0).max(1.0)).sqrt() / n as f64;
    let active = s.active.iter().filter(|&&a| a).count();
    LambdaGradient {
        mean: mean as f32,
        z: if se > 0.0 { (mean / se) as f32 } else { 0.0 },
        active: active as f32 / n as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Eq. 5's scores of `(lambda, A_rl(a), A_rule(a))` rows.
    fn mixture_scores(rows: &[(f32, f32, f32)]) -> (Vec<f32>, Vec<bool>) {
        rows.iter().map(|&(l, a, b)| mixture_score(l, a, b)).unzip()
    }

    /// Two environments, two steps (samples 0 and 2 are environment 0's). By hand, with the
    /// executed action's (lambda, A_rl, A_rule, advantage):
    /// 0: (0.5, 0.9, 0.1, 1): d log A_final / d logit = 0.8 * 0.25 / 0.5 = 0.4, g = 0.4;
    /// 1: (0.5, 0.1, 0.9, -1): -0.4, g = 0.4; 2: (0.2, 0.5, 0.5, 3): 0, g = 0;
    /// 3: (0.2, 1.0, 0.0, -0.5): 1.0 * 0.16 / 0.2 = 0.8, g = -0.4. Mean 0.1, active 3 of 4.
    /// Blocks of one step: deviations 0.3, 0.3, -0.1, -0.5, squares 0.44, times 4/3, root
    /// 0.7659417, over 4: se 0.1914854, z 0.5222330. Blocks of two steps (one per environment):
    /// sums 0.4 and 0.0 against 2 * 0.1, squares 0.08, times 2, root 0.4, over 4: se 0.1, z 1.
    #[test]
    fn the_gradient_its_z_and_the_active_share_are_hand_computed() {
        let (scores, active) = mixture_scores(&[
            (0.5, 0.9, 0.1),
            (0.5, 0.1, 0.9),
            (0.2, 0.5, 0.5),
            (0.2, 1.0, 0.0),
        ]);
        let s = LambdaSamples {
            advantages: &[1.0, -1.0, 3.0, -0.5],
            scores: &scores,
            active: &active,
            envs: 2,
        };
        let by_step = lambda_gradient(&s, 1);
        assert!((by_step.mean - 0.1).abs() < 1e-6, "{by_step:?}");
        assert!((by_step.z - 0.522_233).abs() < 1e-5, "{by_step:?}");
        assert_eq!(by_step.active, 0.75);
        let by_env = lambda_gradient(&s, 2);
        assert!((by_env.mean - 0.1).abs() < 1e-6);
        assert!((by_env.z - 1.0).abs() < 1e-5, "{by_env:?}");
    }

    /// A held driver, one environment, four steps with draws at steps 0 and 2: lambda 0.3 and
    /// the Category Net drawn (score 0.7), then lambda 0.6 and the Rule Model drawn (-0.6);
    /// advantages 2, 5, -1, 7: g = 1.4, 0, 0.6, 0, mean 0.5, active 2 of 4. Blocks of two steps:
    /// sums 1.4 and 0.6 against 2 * 0.5, deviations 0.4 and -0.4, squares 0.32, times 2, root
    /// 0.8, over 4: se 0.2, z 2.5.
    #[test]
    fn a_held_drivers_gradient_counts_the_draws_alone() {
        let rows = [
            (0.3, true, true),
            (0.3, true, false),
            (0.6, false, true),
            (0.6, false, false),
        ];
        let (scores, active): (Vec<f32>, Vec<bool>) =
            rows.iter().map(|&(l, rl, d)| draw_score(l, rl, d)).unzip();
        let s = LambdaSamples {
            advantages: &[2.0, 5.0, -1.0, 7.0],
            scores: &scores,
            active: &active,
            envs: 1,
        };
        let g = lambda_gradient(&s, 2);
        assert!((g.mean - 0.5).abs() < 1e-6, "{g:?}");
        assert!((g.z - 2.5).abs() < 1e-5, "{g:?}");
        assert_eq!(g.active, 0.5);
    }

    /// Along a feature 0, 2, 4 (mean 2, sd sqrt(8/3) = 1.6329932): the scores 1, 1, 3 become
    /// -1.2247449, 0 and 3.6742346; a constant feature gives 0 everywhere.
    #[test]
    fn scores_along_a_feature_are_standardised_by_hand() {
        let got = scores_along(&[1.0, 1.0, 3.0], &[0.0, 2.0, 4.0]);
        for (a, b) in got.iter().zip([-1.224_744_9, 0.0, 3.674_234_6]) {
            assert!((a - b).abs() < 1e-6, "{got:?}");
        }
        assert_eq!(scores_along(&[1.0, 2.0], &[0.5, 0.5]), [0.0, 0.0]);
    }

    #[test]
    fn no_disagreement_gives_no_gradient() {
        let (scores, active) = mixture_scores(&[(0.3, 0.25, 0.25), (0.7, 0.25, 0.25)]);
        let s = LambdaSamples {
            advantages: &[2.0, -1.0],
            scores: &scores,
            active: &active,
            envs: 1,
        };
        assert_eq!(
            lambda_gradient(&s, 32),
            LambdaGradient {
                mean: 0.0,
                z: 0.0,
                active: 0.0
            }
        );
    }
}

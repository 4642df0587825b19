//! How much of PPO's gradient on lambda is signal (ours, a diagnostic of stage 2, logged per
//! update in `metrics.jsonl`). Each sample's share of the surrogate's gradient, at the rollout's
//! own policy (ratio 1), with respect to a shift of lambda's logit shared by every sample:
//! `g = A d log A_final(a) / d logit = A (A_rl(a) - A_rule(a)) lambda (1 - lambda) / A_final(a)`
//! (Eq. 5), which is 0 wherever the Category Net and the Rule Model give the executed action the
//! same probability. Its mean says which way PPO pushes lambda's mean; the mean over its standard
//! error (z) says whether the rollout could tell that direction from noise. Consecutive steps of
//! one environment share their advantages' future (GAE), so the error is taken over blocks of
//! consecutive steps of one environment (a cluster-robust standard error), not over samples.

/// The per-sample gradient's mean, its z score and the share of samples where lambda matters.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct LambdaGradient {
    /// Mean over samples of `g` (positive: the advantages pay for a larger lambda).
    pub(crate) mean: f32,
    /// `mean` over its block standard error (0 when it cannot be estimated).
    pub(crate) z: f32,
    /// Share of samples where `|A_rl(a) - A_rule(a)| > 0.05`.
    pub(crate) active: f32,
}

/// The rollout's samples, time-major (`index = step * envs + env`).
pub(crate) struct LambdaSamples<'a> {
    /// The advantages PPO uses (normalised over the rollout when PPO normalises them).
    pub(crate) advantages: &'a [f32],
    pub(crate) actions: &'a [i64],
    /// A_rl `[n * 4]`.
    pub(crate) a_rl: &'a [f32],
    /// A_rule `[n * 4]`.
    pub(crate) a_rule: &'a [f32],
    pub(crate) lambdas: &'a [f32],
    pub(crate) envs: usize,
}

/// Consecutive steps of one environment per block of the standard error (about twice GAE's
/// reach at gamma 0.99, lambda 0.95).
pub(crate) const GRADIENT_BLOCK_STEPS: usize = 32;

/// The gradient statistics of `s` with blocks of `block` steps.
pub(crate) fn lambda_gradient(s: &LambdaSamples<'_>, block: usize) -> LambdaGradient {
    let n = s.actions.len();
    if n == 0 || s.envs == 0 {
        return LambdaGradient::default();
    }
    let blocks_per_env = (n / s.envs).div_ceil(block.max(1));
    let (mut sums, mut sizes) = (
        vec![0.0f64; s.envs * blocks_per_env],
        vec![0.0f64; s.envs * blocks_per_env],
    );
    let (mut total, mut active) = (0.0f64, 0usize);
    for i in 0..n {
        let a = s.actions[i] as usize;
        let (p_rl, p_rule, l) = (s.a_rl[4 * i + a], s.a_rule[4 * i + a], s.lambdas[i]);
        let mixed = (l * p_rl + (1.0 - l) * p_rule).max(aprr_policy::MIN_PROB);
        let g = f64::from(s.advantages[i] * (p_rl - p_rule) * l * (1.0 - l) / mixed);
        let b = (i % s.envs) * blocks_per_env + (i / s.envs) / block.max(1);
        sums[b] += g;
        sizes[b] += 1.0;
        total += g;
        active += usize::from((p_rl - p_rule).abs() > 0.05);
    }
    let mean = total / n as f64;
    let used: Vec<(f64, f64)> = sums.into_iter().zip(sizes).filter(|p| p.1 > 0.0).collect();
    let k = used.len() as f64;
    let spread: f64 = used.iter().map(|(s, m)| (s - m * mean).powi(2)).sum();
    let se = (spread * k / (k - 1.0).max(1.0)).sqrt() / n as f64;
    LambdaGradient {
        mean: mean as f32,
        z: if se > 0.0 { (mean / se) as f32 } else { 0.0 },
        active: active as f32 / n as f32,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        let one_hot = |k: usize, p: f32| {
            let mut v = [(1.0 - p) / 3.0; 4];
            v[k] = p;
            v
        };
        let a_rl: Vec<f32> = [0.9, 0.1, 0.5, 1.0]
            .iter()
            .flat_map(|&p| one_hot(1, p))
            .collect();
        let a_rule: Vec<f32> = [0.1, 0.9, 0.5, 0.0]
            .iter()
            .flat_map(|&p| one_hot(1, p))
            .collect();
        let s = LambdaSamples {
            advantages: &[1.0, -1.0, 3.0, -0.5],
            actions: &[1, 1, 1, 1],
            a_rl: &a_rl,
            a_rule: &a_rule,
            lambdas: &[0.5, 0.5, 0.2, 0.2],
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

    #[test]
    fn no_disagreement_gives_no_gradient() {
        let a = [0.25f32; 8];
        let s = LambdaSamples {
            advantages: &[2.0, -1.0],
            actions: &[0, 3],
            a_rl: &a,
            a_rule: &a,
            lambdas: &[0.3, 0.7],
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

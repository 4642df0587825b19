//! Two runs on the same episodes compared episode by episode: the paired bootstrap interval of
//! the difference of a metric's means, and the exact McNemar test on success (what a reviewer
//! asks of "B beats A on these 400 episodes").

use crate::episode_result::EpisodeResult;
use crate::error::EvalResult;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

/// Bootstrap resamples of a [`PairedDifference`].
pub const BOOTSTRAP_RESAMPLES: usize = 10_000;
/// The resampling stream's seed (fixed: the same runs give the same interval).
const BOOTSTRAP_SEED: u64 = 0xb007_57a9;

/// The difference of one metric's means, B - A, with its 95% paired bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PairedDifference {
    /// Mean of A.
    pub a: f64,
    /// Mean of B.
    pub b: f64,
    /// B - A.
    pub difference: f64,
    /// 2.5th percentile of the resampled differences.
    pub low: f64,
    /// 97.5th percentile.
    pub high: f64,
}

/// A metric's mean over episodes with its 95% bootstrap interval (episodes resampled).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MeanInterval {
    /// The mean.
    pub mean: f64,
    /// 2.5th percentile of the resampled means.
    pub low: f64,
    /// 97.5th percentile.
    pub high: f64,
}

/// The exact McNemar test on paired successes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct McNemar {
    /// Episodes only A succeeded on.
    pub only_a: usize,
    /// Episodes only B succeeded on.
    pub only_b: usize,
    /// Two-sided exact p-value (binomial with p = 1/2 on the discordant pairs).
    pub p_value: f64,
}

/// The mean of `v` with its 95% bootstrap interval ([`BOOTSTRAP_RESAMPLES`] resamples of the
/// episodes, the same fixed seed as [`paired_bootstrap`]); NaN for no values.
pub fn bootstrap_mean(v: &[f64]) -> MeanInterval {
    if v.is_empty() {
        return MeanInterval {
            mean: f64::NAN,
            low: f64::NAN,
            high: f64::NAN,
        };
    }
    let zeros = vec![0.0; v.len()];
    let d = paired_bootstrap(&zeros, v);
    MeanInterval {
        mean: d.difference,
        low: d.low,
        high: d.high,
    }
}

/// The paired bootstrap of `b[i] - a[i]` (same length, same episodes in the same order).
pub fn paired_bootstrap(a: &[f64], b: &[f64]) -> PairedDifference {
    let n = a.len().min(b.len());
    let d: Vec<f64> = (0..n).map(|i| b[i] - a[i]).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(BOOTSTRAP_SEED);
    let mut means: Vec<f64> = (0..BOOTSTRAP_RESAMPLES)
        .map(|_| {
            let s: f64 = (0..n).map(|_| d[rng.random_range(0..n.max(1))]).sum();
            s / n.max(1) as f64
        })
        .collect();
    means.sort_by(f64::total_cmp);
    PairedDifference {
        a: mean(&a[..n]),
        b: mean(&b[..n]),
        difference: mean(&d),
        low: percentile(&means, 0.025),
        high: percentile(&means, 0.975),
    }
}

/// The `q` quantile of sorted `v` by linear interpolation between closest ranks.
pub fn percentile(v: &[f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let x = q * (v.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let j = (i + 1).min(v.len() - 1);
    v[i] + f * (v[j] - v[i])
}

/// The exact McNemar test of paired successes `a[i]`, `b[i]`.
pub fn mcnemar(a: &[bool], b: &[bool]) -> McNemar {
    let only_a = a.iter().zip(b).filter(|(x, y)| **x && !**y).count();
    let only_b = a.iter().zip(b).filter(|(x, y)| !**x && **y).count();
    let n = only_a + only_b;
    let k = only_a.min(only_b);
    // P(X <= k) for X ~ Binomial(n, 1/2), summed in logs to stay finite for large n.
    let ln_choose = |n: usize, k: usize| ln_factorial(n) - ln_factorial(k) - ln_factorial(n - k);
    let tail: f64 = (0..=k)
        .map(|i| (ln_choose(n, i) - n as f64 * std::f64::consts::LN_2).exp())
        .sum();
    McNemar {
        only_a,
        only_b,
        p_value: (2.0 * tail).min(1.0),
    }
}

fn ln_factorial(n: usize) -> f64 {
    (2..=n).map(|i| (i as f64).ln()).sum()
}

/// Episode records of two runs matched by episode id: those of `a` and `b` on the episodes
/// both hold, in id order; an error when they share none.
pub fn match_episodes<'a>(
    a: &'a [EpisodeResult],
    b: &'a [EpisodeResult],
) -> EvalResult<Vec<(&'a EpisodeResult, &'a EpisodeResult)>> {
    let rows = crate::replicates::match_runs(a, &[b])?;
    Ok(rows.into_iter().map(|(r, bs)| (r, bs[0])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-computed: 1 episode only A solved, 6 only B: n = 7, P(X <= 1) = (1 + 7) / 128,
    /// p = 0.125; 0 and 5: 2 / 32 = 0.0625; equal counts give p = 1 (capped).
    #[test]
    fn mcnemar_is_the_exact_binomial_test() {
        let pairs = |only_a: usize, only_b: usize, both: usize| {
            let mut a = vec![true; only_a];
            let mut b = vec![false; only_a];
            a.extend(vec![false; only_b]);
            b.extend(vec![true; only_b]);
            a.extend(vec![true; both]);
            b.extend(vec![true; both]);
            mcnemar(&a, &b)
        };
        let m = pairs(1, 6, 10);
        assert_eq!((m.only_a, m.only_b), (1, 6));
        assert!((m.p_value - 0.125).abs() < 1e-12, "{m:?}");
        assert!((pairs(0, 5, 3).p_value - 0.0625).abs() < 1e-12);
        assert_eq!(pairs(4, 4, 0).p_value, 1.0);
        assert_eq!(pairs(0, 0, 7).p_value, 1.0);
    }

    /// Percentiles by interpolation between ranks: of 0, 1, ..., 10 the 2.5th is 0.25 and the
    /// 97.5th 9.75; a constant difference has a zero-width interval at that value.
    #[test]
    fn bootstrap_intervals_are_percentiles_of_resampled_means() {
        let v: Vec<f64> = (0..=10).map(f64::from).collect();
        assert!((percentile(&v, 0.025) - 0.25).abs() < 1e-12);
        assert!((percentile(&v, 0.975) - 9.75).abs() < 1e-12);
        let a = vec![0.0; 50];
        let b = vec![0.5; 50];
        let d = paired_bootstrap(&a, &b);
        assert_eq!((d.difference, d.low, d.high), (0.5, 0.5, 0.5));
        // Half the episodes gained one success: the interval holds the 0.5 difference and
        // excludes 0; the same inputs give the same interval.
        let a = vec![0.0; 100];
        let b: Vec<f64> = (0..100).map(|i| (i % 2) as f64).collect();
        let d = paired_bootstrap(&a, &b);
        assert!(
            d.low > 0.35 && d.low < 0.5 && d.high > 0.5 && d.high < 0.65,
            "{d:?}"
        );
        assert_eq!(d, paired_bootstrap(&a, &b));
    }

    /// One sample's bootstrap: a constant has a zero-width interval; 0/1 values with mean 0.5 over
    /// 400 episodes have a standard error of 0.025, so the 95% interval is about 0.5 +- 0.049;
    /// no values give NaN.
    #[test]
    fn a_single_sample_bootstrap_resamples_the_episodes() {
        let c = bootstrap_mean(&[0.25; 10]);
        assert_eq!((c.mean, c.low, c.high), (0.25, 0.25, 0.25));
        let v: Vec<f64> = (0..400).map(|i| (i % 2) as f64).collect();
        let m = bootstrap_mean(&v);
        assert_eq!(m.mean, 0.5);
        assert!(
            (m.low - 0.451).abs() < 0.01 && (m.high - 0.549).abs() < 0.01,
            "{m:?}"
        );
        assert!(bootstrap_mean(&[]).mean.is_nan());
    }
}

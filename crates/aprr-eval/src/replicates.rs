//! Replicates: several runs of one sampling agent (RL*, APRR) on the same episodes, each with
//! its own action seed (`aprr eval --action-seed S`). Averaged per episode they estimate the
//! agent's success probability on each episode, so a paired comparison with a deterministic
//! baseline carries less of the sampling noise; their disagreement on an episode measures how
//! much of its outcome the action stream alone decides.

use crate::episode_result::EpisodeResult;
use crate::error::{EvalError, EvalResult};
use serde::Serialize;
use std::collections::BTreeMap;

/// Episode records of a baseline and of every replicate, matched by episode id: for each
/// episode that the baseline and all replicates hold, in id order, the baseline's record and
/// the replicates' (in the order given); an error when there is no replicate or no episode
/// common to all.
pub fn match_replicates<'a>(
    a: &'a [EpisodeResult],
    replicates: &'a [Vec<EpisodeResult>],
) -> EvalResult<Vec<(&'a EpisodeResult, Vec<&'a EpisodeResult>)>> {
    if replicates.is_empty() {
        return Err(EvalError::Invalid(
            "no run to compare with the baseline".into(),
        ));
    }
    let runs: Vec<&[EpisodeResult]> = replicates.iter().map(Vec::as_slice).collect();
    match_runs(a, &runs)
}

/// The records of `a` and of each of `others` on the episodes all of them hold, in id order
/// (`others` in the order given); an error when there is none.
pub(crate) fn match_runs<'a>(
    a: &'a [EpisodeResult],
    others: &[&'a [EpisodeResult]],
) -> EvalResult<Vec<(&'a EpisodeResult, Vec<&'a EpisodeResult>)>> {
    let by_id: Vec<BTreeMap<u32, &EpisodeResult>> = others
        .iter()
        .map(|run| run.iter().map(|r| (r.episode, r)).collect())
        .collect();
    let mut rows: Vec<_> = a
        .iter()
        .filter_map(|r| {
            let bs: Option<Vec<&EpisodeResult>> =
                by_id.iter().map(|m| m.get(&r.episode).copied()).collect();
            bs.map(|bs| (r, bs))
        })
        .collect();
    rows.sort_by_key(|(r, _)| r.episode);
    if rows.is_empty() {
        return Err(EvalError::Invalid(
            "the runs share no episodes: a paired comparison needs the same episodes".into(),
        ));
    }
    Ok(rows)
}

/// How the replicates' successes spread: between runs, and within episodes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ReplicateSpread {
    /// Replicates.
    pub replicates: usize,
    /// Episodes (those all replicates hold).
    pub episodes: usize,
    /// Success rate of each replicate (0-1).
    pub success_rate: Vec<f64>,
    /// Sample standard deviation of those rates (0 for one replicate).
    pub success_rate_sd: f64,
    /// Episodes on which the replicates do not all agree (some succeed, some fail).
    pub split_episodes: usize,
    /// The action stream's share of a single run's outcome variance: the mean over episodes of
    /// the unbiased within-episode variance of success, over the pooled variance `p (1 - p)` of
    /// all outcomes (0: the episode decides everything; 1: the stream does). `NaN` for one
    /// replicate or a pooled variance of 0.
    pub within_share: f64,
}

/// The spread of `successes[e][r]` (episode `e`, replicate `r`; every row the same length).
pub fn replicate_spread(successes: &[Vec<bool>]) -> ReplicateSpread {
    let episodes = successes.len();
    let r = successes.first().map_or(0, Vec::len);
    let rate =
        |j: usize| successes.iter().filter(|row| row[j]).count() as f64 / episodes.max(1) as f64;
    let success_rate: Vec<f64> = (0..r).map(rate).collect();
    let mean = success_rate.iter().sum::<f64>() / r.max(1) as f64;
    let success_rate_sd = if r > 1 {
        let ss: f64 = success_rate.iter().map(|p| (p - mean).powi(2)).sum();
        (ss / (r - 1) as f64).sqrt()
    } else {
        0.0
    };
    let split_episodes = successes
        .iter()
        .filter(|row| row.iter().any(|&s| s) && !row.iter().all(|&s| s))
        .count();
    let pooled = mean * (1.0 - mean);
    let within_share = if r > 1 && pooled > 0.0 {
        let within: f64 = successes
            .iter()
            .map(|row| {
                let p = row.iter().filter(|&&s| s).count() as f64 / r as f64;
                p * (1.0 - p) * r as f64 / (r - 1) as f64
            })
            .sum::<f64>()
            / episodes as f64;
        within / pooled
    } else {
        f64::NAN
    };
    ReplicateSpread {
        replicates: r,
        episodes,
        success_rate,
        success_rate_sd,
        split_episodes,
        within_share,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Hand-computed: 4 episodes, 2 replicates. Rows (T,T), (T,F), (F,F), (F,T): rates 0.5 and
    /// 0.5 (sd 0); 2 split episodes; within-episode variances 0, 0.5, 0, 0.5 (p (1 - p) * 2 / 1
    /// at p = 1/2), mean 0.25, over the pooled 0.25: share 1.0.
    #[test]
    fn spread_of_two_replicates_by_hand() {
        let s = replicate_spread(&[
            vec![true, true],
            vec![true, false],
            vec![false, false],
            vec![false, true],
        ]);
        assert_eq!(s.success_rate, vec![0.5, 0.5]);
        assert_eq!(s.success_rate_sd, 0.0);
        assert_eq!(s.split_episodes, 2);
        assert!((s.within_share - 1.0).abs() < 1e-12, "{s:?}");
    }

    /// Replicates that always agree leave the stream no share; rates 0.75 and 0.25 have a
    /// sample sd of sqrt(0.125) = 0.3536; one replicate has no within share.
    #[test]
    fn agreement_gives_zero_share_and_rates_spread_by_hand() {
        let agree = replicate_spread(&[vec![true, true], vec![false, false]]);
        assert_eq!((agree.split_episodes, agree.within_share), (0, 0.0));
        let apart = replicate_spread(&[
            vec![true, false],
            vec![true, false],
            vec![true, true],
            vec![false, false],
        ]);
        assert!((apart.success_rate_sd - 0.125f64.sqrt()).abs() < 1e-12);
        assert!(
            replicate_spread(&[vec![true], vec![false]])
                .within_share
                .is_nan()
        );
    }
}

//! The tables' data: every requested row in each of its modes (measured or why not), its paired
//! difference to Rule* on the same episodes, and the paper's claims checked.

use crate::claims::{CLAIMS, Claim, ClaimMetric, Verdict, verdict};
use crate::row_metrics::{EpisodeValue, RowMetrics, pic, success};
use crate::rows::{PaperValue, Row};
use crate::seed_spread::SeedSpread;
use aprr_eval::{
    BOOTSTRAP_RESAMPLES, EpisodeResult, McNemar, PairedDifference, match_episodes, mcnemar,
    paired_bootstrap,
};
use aprr_perception::PerceptionMode;
use serde::Serialize;

/// One row in one mode, as the caller ran it.
pub struct RowRun {
    /// The row.
    pub row: &'static Row,
    /// The perception mode.
    pub mode: PerceptionMode,
    /// Its run directory, relative to the output directory.
    pub run_dir: String,
    /// The `aprr eval` command that gives the same run.
    pub command: String,
    /// Its episodes, or why it was not run.
    pub outcome: Result<Vec<EpisodeResult>, String>,
}

/// A paired comparison of two runs on the episodes both hold (B - A; SR in %).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Paired {
    /// Episodes in both.
    pub episodes: usize,
    /// SR difference (points) with its 95% paired bootstrap interval.
    pub sr: PairedDifference,
    /// PIC difference.
    pub pic: PairedDifference,
    /// The exact McNemar test on success.
    pub mcnemar: McNemar,
}

/// One row in one mode of the tables.
#[derive(Clone, Debug, Serialize)]
pub struct Entry {
    /// The row's key.
    pub key: &'static str,
    /// Its name.
    pub name: &'static str,
    /// The tables it is in.
    pub tables: &'static [u8],
    /// A row of ours (not in the paper).
    pub ours: bool,
    /// The perception mode (`gt`, `sim-detector`).
    pub perception: &'static str,
    /// Its run directory, relative to the output directory.
    pub run_dir: String,
    /// The `aprr eval` command of the same run.
    pub command: String,
    /// The paper's value.
    pub paper: Option<PaperValue>,
    /// Why it is not available (`None`: measured).
    pub unavailable: Option<String>,
    /// Our metrics (measured rows).
    pub metrics: Option<RowMetrics>,
    /// Its paired difference to Rule* in the same mode (measured rows other than Rule*, when
    /// Rule* was run).
    pub vs_rule: Option<Paired>,
}

/// A claim checked.
#[derive(Clone, Debug, Serialize)]
pub struct ClaimCheck {
    /// The claim.
    pub claim: Claim,
    /// The perception mode of the better row (`gt`, `sim-detector`).
    pub perception: &'static str,
    /// The paired comparison, worse as A and better as B (`None`: a row is missing).
    pub paired: Option<Paired>,
    /// What the data says at 95%.
    pub verdict: Verdict,
}

/// Both tables.
#[derive(Clone, Debug, Serialize)]
pub struct Tables {
    /// Episodes requested per row.
    pub episodes: usize,
    /// Bootstrap resamples of every interval.
    pub resamples: usize,
    /// The entries, in the catalogue's order, each row's modes in the order ground truth, detector.
    pub entries: Vec<Entry>,
    /// The paper's claims.
    pub claims: Vec<ClaimCheck>,
    /// Training-seed variance of the retrained rows (empty without `--train-seeds`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub seeds: Vec<SeedSpread>,
}

/// The paired comparison of `a` and `b` (B - A) on their common episodes.
pub fn paired(a: &[EpisodeResult], b: &[EpisodeResult]) -> Option<Paired> {
    let pairs = match_episodes(a, b).ok()?;
    let diff = |f: EpisodeValue, scale: f64| {
        let x: Vec<f64> = pairs.iter().map(|(p, _)| f(p) * scale).collect();
        let y: Vec<f64> = pairs.iter().map(|(_, q)| f(q) * scale).collect();
        paired_bootstrap(&x, &y)
    };
    let ok = |i: usize| -> Vec<bool> {
        pairs
            .iter()
            .map(|p| [p.0, p.1][i].metrics.success)
            .collect()
    };
    Some(Paired {
        episodes: pairs.len(),
        sr: diff(success, 100.0),
        pic: diff(pic, 1.0),
        mcnemar: mcnemar(&ok(0), &ok(1)),
    })
}

impl Tables {
    /// The tables of `runs` (`episodes`: the number requested per row).
    pub fn build(episodes: usize, runs: &[RowRun]) -> Self {
        let find = |key: &str, mode: PerceptionMode| {
            runs.iter()
                .find(|r| r.row.key == key && r.mode == mode)
                .and_then(|r| r.outcome.as_ref().ok())
        };
        let entries = runs
            .iter()
            .map(|r| {
                let results = r.outcome.as_ref().ok();
                let vs_rule = match (results, find("rule", r.mode)) {
                    (Some(b), Some(a)) if r.row.key != "rule" => paired(a, b),
                    _ => None,
                };
                Entry {
                    key: r.row.key,
                    name: r.row.name,
                    tables: r.row.tables,
                    ours: r.row.ours,
                    perception: r.mode.name(),
                    run_dir: r.run_dir.clone(),
                    command: r.command.clone(),
                    paper: r.row.paper_value(r.mode),
                    unavailable: r.outcome.as_ref().err().cloned(),
                    metrics: results.map(|v| RowMetrics::of(v)),
                    vs_rule,
                }
            })
            .collect();
        let claims = CLAIMS
            .iter()
            .map(|c| check(c, find(c.better.0, c.better.1), find(c.worse.0, c.worse.1)))
            .collect();
        Self {
            episodes,
            resamples: BOOTSTRAP_RESAMPLES,
            entries,
            claims,
            seeds: Vec::new(),
        }
    }

    /// The tables with the seed spreads of retrained rows.
    pub fn with_seeds(mut self, seeds: Vec<SeedSpread>) -> Self {
        self.seeds = seeds;
        self
    }
}

fn check(
    c: &Claim,
    better: Option<&Vec<EpisodeResult>>,
    worse: Option<&Vec<EpisodeResult>>,
) -> ClaimCheck {
    let p = match (better, worse) {
        (Some(b), Some(w)) => paired(w, b),
        _ => None,
    };
    let v = match &p {
        None => Verdict::Unavailable,
        Some(p) => {
            let d = match c.metric {
                ClaimMetric::Sr => p.sr,
                ClaimMetric::Pic => p.pic,
            };
            verdict(c.strict, d.low, d.high)
        }
    };
    ClaimCheck {
        claim: *c,
        perception: c.better.1.name(),
        paired: p,
        verdict: v,
    }
}

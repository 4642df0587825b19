//! `aprr compare`: two evaluation runs on the same episodes, episode by episode: each metric's
//! difference with its 95% paired bootstrap interval, the exact McNemar test on success, and,
//! when the second run has a last mile, what the last mile changed after the exploration STOP.

use anyhow::{Context, Result};
use aprr_eval::{
    BOOTSTRAP_RESAMPLES, EpisodeResult, PairedDifference, match_episodes, mcnemar,
    paired_bootstrap, read_results,
};
use clap::Parser;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `aprr compare`.
#[derive(Parser)]
pub struct Args {
    /// The baseline run directory (A).
    a: PathBuf,
    /// The run compared with it (B), on the same episodes.
    b: PathBuf,
    /// One JSON object instead of the markdown table.
    #[arg(long)]
    json: bool,
}

/// A metric's value for one episode.
type Metric = fn(&EpisodeResult) -> f64;

/// The compared metrics: name and value of an episode.
const METRICS: [(&str, Metric); 6] = [
    ("SR", |r| f64::from(u8::from(r.metrics.success))),
    ("oriented SR", |r| {
        f64::from(u8::from(r.metrics.oriented_success))
    }),
    ("PIC", |r| f64::from(r.metrics.pic)),
    ("DTG (m)", |r| f64::from(r.metrics.dtg)),
    ("SPL", |r| f64::from(r.metrics.spl)),
    ("steps", |r| f64::from(r.steps)),
];

fn results(dir: &Path) -> Result<Vec<EpisodeResult>> {
    let path = dir.join("episodes.jsonl");
    anyhow::ensure!(
        path.exists(),
        "{}: no such file (not a run directory?)",
        path.display()
    );
    read_results(&path).with_context(|| format!("reading {}", path.display()))
}

pub fn run(a: Args) -> Result<()> {
    let (ra, rb) = (results(&a.a)?, results(&a.b)?);
    let pairs = match_episodes(&ra, &rb)?;
    let rows: Vec<(&str, PairedDifference)> = METRICS
        .iter()
        .map(|(name, f)| {
            let x: Vec<f64> = pairs.iter().map(|(p, _)| f(p)).collect();
            let y: Vec<f64> = pairs.iter().map(|(_, q)| f(q)).collect();
            (*name, paired_bootstrap(&x, &y))
        })
        .collect();
    let success = |i: usize| {
        pairs
            .iter()
            .map(|p| [p.0, p.1][i].metrics.success)
            .collect::<Vec<_>>()
    };
    let test = mcnemar(&success(0), &success(1));
    let last_mile = last_mile_changes(&pairs);
    if a.json {
        let metrics: serde_json::Map<String, serde_json::Value> = rows
            .iter()
            .map(|(n, d)| (n.to_string(), json!(d)))
            .collect();
        let out = json!({
            "episodes": pairs.len(),
            "resamples": BOOTSTRAP_RESAMPLES,
            "metrics": metrics,
            "mcnemar": test,
            "last_mile": last_mile,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }
    println!(
        "{} episodes in both; B = {}, A = {}; 95% paired bootstrap intervals ({BOOTSTRAP_RESAMPLES} resamples)\n",
        pairs.len(),
        a.b.display(),
        a.a.display()
    );
    println!("| metric | A | B | B - A | 95% interval |\n|---|---|---|---|---|");
    for (name, d) in &rows {
        let scale = if name.contains("SR") { 100.0 } else { 1.0 };
        println!(
            "| {name} | {:.4} | {:.4} | {:+.4} | [{:+.4}, {:+.4}] |",
            d.a * scale,
            d.b * scale,
            d.difference * scale,
            d.low * scale,
            d.high * scale
        );
    }
    println!(
        "\nMcNemar (exact): {} episodes succeed only in A, {} only in B, p = {:.2e}",
        test.only_a, test.only_b, test.p_value
    );
    if let Some(lm) = last_mile.as_object() {
        println!(
            "Last mile of B: {} hand-overs ({} on confirmation); a STOP at the hand-over would have \
             succeeded in {}; the last mile turned {} failures into successes and {} successes \
             into failures",
            lm["hand_overs"], lm["confirmed"], lm["success_at_hand_over"], lm["gained"], lm["lost"]
        );
    }
    Ok(())
}

/// What B's last mile changed: hand-overs, STOPs there that would have succeeded, and the
/// episodes it turned from failure to success and back (`null` without a last mile).
fn last_mile_changes(pairs: &[(&EpisodeResult, &EpisodeResult)]) -> serde_json::Value {
    let stops: Vec<_> = pairs
        .iter()
        .filter_map(|(_, b)| b.exploration_stop.map(|s| (s, b.metrics.success)))
        .collect();
    if stops.is_empty() {
        return serde_json::Value::Null;
    }
    let count = |f: &dyn Fn(&(aprr_eval::ExplorationStop, bool)) -> bool| {
        stops.iter().filter(|s| f(s)).count()
    };
    json!({
        "hand_overs": stops.len(),
        "confirmed": count(&|(s, _)| s.confirmed),
        "success_at_hand_over": count(&|(s, _)| s.success_if_stopped),
        "gained": count(&|(s, ok)| *ok && !s.success_if_stopped),
        "lost": count(&|(s, ok)| !*ok && s.success_if_stopped),
    })
}

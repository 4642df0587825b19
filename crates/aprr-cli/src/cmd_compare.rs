//! `aprr compare`: two evaluation runs on the same episodes, episode by episode: each metric's
//! difference with its 95% paired bootstrap interval, the exact McNemar test on success, and,
//! when the second run has a last mile, what the last mile changed after the exploration STOP.
//! Several B runs are replicates of one sampling agent (`aprr eval --action-seed S`): B's value on
//! an episode is then their mean, McNemar is per replicate, and the replicates' spread is shown.

use anyhow::{Context, Result};
use aprr_eval::{
    BOOTSTRAP_RESAMPLES, EpisodeResult, McNemar, PairedDifference, ReplicateSpread, RunManifest,
    match_replicates, mcnemar, paired_bootstrap, read_results, replicate_spread,
};
use clap::Parser;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `aprr compare`.
#[derive(Parser)]
pub struct Args {
    /// The baseline run directory (A).
    a: PathBuf,
    /// The run compared with it (B), on the same episodes; several: replicates of one sampling
    /// agent with different `--action-seed`s, averaged per episode (on the episodes all hold).
    #[arg(required = true)]
    b: Vec<PathBuf>,
    /// One JSON object instead of the markdown table.
    #[arg(long)]
    json: bool,
    /// Also draw the episodes counted by how many of B's runs succeed, by A's outcome (PNG or
    /// SVG by the extension).
    #[arg(long)]
    plot: Option<PathBuf>,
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

/// What `aprr compare` found: per metric B - A, McNemar and the last mile per B run, and the
/// replicates' spread (several B runs).
struct Comparison {
    episodes: usize,
    differences: Vec<(&'static str, PairedDifference)>,
    tests: Vec<McNemar>,
    last_mile: Vec<serde_json::Value>,
    spread: Option<ReplicateSpread>,
}

pub fn run(a: Args) -> Result<()> {
    let ra = results(&a.a)?;
    let rb = a.b.iter().map(|d| results(d)).collect::<Result<Vec<_>>>()?;
    if a.b.len() > 1 {
        check_replicates(&a.b)?;
    }
    let rows = match_replicates(&ra, &rb)?;
    let a_success: Vec<bool> = rows.iter().map(|(p, _)| p.metrics.success).collect();
    let successes: Vec<Vec<bool>> = rows
        .iter()
        .map(|(_, bs)| bs.iter().map(|r| r.metrics.success).collect())
        .collect();
    let c = compare(&rows, &a_success, &successes);
    if let Some(path) = &a.plot {
        let b = match a.b.len() {
            1 => a.b[0].display().to_string(),
            n => format!("{} and {} more", a.b[0].display(), n - 1),
        };
        let names = (a.a.display().to_string(), b);
        let figure = crate::replicate_plot::ReplicatePlot::new(&a_success, &successes, names);
        aprr_plot::write_figure(path, &figure)?;
    }
    if a.json {
        print_json(&c)
    } else {
        print_markdown(&a, &c);
        Ok(())
    }
}

/// The comparison of A with B's runs on `rows` (A's record and B's, per episode).
fn compare(
    rows: &[(&EpisodeResult, Vec<&EpisodeResult>)],
    a_success: &[bool],
    successes: &[Vec<bool>],
) -> Comparison {
    let runs = rows[0].1.len();
    let mean_of =
        |f: Metric, bs: &[&EpisodeResult]| bs.iter().map(|r| f(r)).sum::<f64>() / bs.len() as f64;
    let differences = METRICS
        .iter()
        .map(|(name, f)| {
            let x: Vec<f64> = rows.iter().map(|(p, _)| f(p)).collect();
            let y: Vec<f64> = rows.iter().map(|(_, bs)| mean_of(*f, bs)).collect();
            (*name, paired_bootstrap(&x, &y))
        })
        .collect();
    let tests = (0..runs)
        .map(|j| {
            let b: Vec<bool> = successes.iter().map(|s| s[j]).collect();
            mcnemar(a_success, &b)
        })
        .collect();
    let last_mile = (0..runs)
        .map(|j| {
            let pairs: Vec<_> = rows.iter().map(|(p, bs)| (*p, bs[j])).collect();
            last_mile_changes(&pairs)
        })
        .collect();
    Comparison {
        episodes: rows.len(),
        differences,
        tests,
        last_mile,
        spread: (runs > 1).then(|| replicate_spread(successes)),
    }
}

/// One JSON object; with replicates, `mcnemar` and `last_mile` are lists (one per replicate) and
/// `replicates` holds their spread.
fn print_json(c: &Comparison) -> Result<()> {
    let metrics: serde_json::Map<String, serde_json::Value> = c
        .differences
        .iter()
        .map(|(n, d)| (n.to_string(), json!(d)))
        .collect();
    let mut out = json!({
        "episodes": c.episodes,
        "resamples": BOOTSTRAP_RESAMPLES,
        "metrics": metrics,
        "mcnemar": c.tests[0],
        "last_mile": c.last_mile[0],
    });
    if let Some(spread) = &c.spread {
        out["replicates"] = json!(spread);
        out["mcnemar"] = json!(c.tests);
        out["last_mile"] = json!(c.last_mile);
    }
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// The markdown table, McNemar per B run, the replicates' spread and the last mile's changes.
fn print_markdown(a: &Args, c: &Comparison) {
    let names: Vec<String> = a.b.iter().map(|d| d.display().to_string()).collect();
    let b_name = match names.len() {
        1 => names[0].clone(),
        n => format!("the mean of {n} replicates ({})", names.join(", ")),
    };
    println!(
        "{} episodes in all runs; B = {b_name}, A = {}; 95% paired bootstrap intervals ({BOOTSTRAP_RESAMPLES} resamples)\n",
        c.episodes,
        a.a.display()
    );
    print_table(&c.differences);
    let which = |j: usize| {
        if names.len() > 1 {
            format!(" ({})", names[j])
        } else {
            String::new()
        }
    };
    for (j, test) in c.tests.iter().enumerate() {
        println!(
            "\nMcNemar (exact){}: {} episodes succeed only in A, {} only in B, p = {:.2e}",
            which(j),
            test.only_a,
            test.only_b,
            test.p_value
        );
    }
    if let Some(s) = &c.spread {
        let rates: Vec<String> = s
            .success_rate
            .iter()
            .map(|p| format!("{:.2}", 100.0 * p))
            .collect();
        println!(
            "\nReplicates: SR {} (sd {:.2}); the replicates disagree on {} of {} episodes; the \
             action stream's share of a run's outcome variance {:.2}",
            rates.join(" / "),
            100.0 * s.success_rate_sd,
            s.split_episodes,
            s.episodes,
            s.within_share
        );
    }
    for (j, lm) in c.last_mile.iter().enumerate() {
        let Some(lm) = lm.as_object() else { continue };
        println!(
            "Last mile of B{}: {} hand-overs ({} on confirmation); a STOP at the hand-over would \
             have succeeded in {}; the last mile turned {} failures into successes and {} successes \
             into failures",
            which(j),
            lm["hand_overs"],
            lm["confirmed"],
            lm["success_at_hand_over"],
            lm["gained"],
            lm["lost"]
        );
    }
}

/// Replicates must be one agent on one set-up, each with its own action seed: their manifests
/// may differ in `action_seed` alone.
fn check_replicates(dirs: &[PathBuf]) -> Result<()> {
    let manifests = dirs
        .iter()
        .map(|d| {
            let path = d.join("run.json");
            let text = std::fs::read_to_string(&path).with_context(|| {
                format!(
                    "reading {} (replicates are checked by their manifests)",
                    path.display()
                )
            })?;
            serde_json::from_str::<RunManifest>(&text)
                .with_context(|| format!("{}: not a run manifest", path.display()))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut seeds = std::collections::BTreeMap::new();
    for (dir, m) in dirs.iter().zip(&manifests) {
        let others: Vec<String> = manifests[0]
            .differences(m)
            .into_iter()
            .filter(|d| !d.starts_with("action_seed "))
            .collect();
        anyhow::ensure!(
            others.is_empty(),
            "{} is not a replicate of {}: {} differ (replicates differ in --action-seed only)",
            dir.display(),
            dirs[0].display(),
            others.join(", ")
        );
        let seed = m.action_seed.unwrap_or(0);
        if let Some(first) = seeds.insert(seed, dir) {
            anyhow::bail!(
                "{} and {} have the same action seed ({seed}): the same episodes twice, not \
                 replicates",
                first.display(),
                dir.display()
            );
        }
    }
    Ok(())
}

/// The markdown table of the differences (SR rows in percent).
fn print_table(rows: &[(&str, PairedDifference)]) {
    println!("| metric | A | B | B - A | 95% interval |\n|---|---|---|---|---|");
    for (name, d) in rows {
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

//! `aprr reproduce`: every row of the paper's Tables 1 and 2 that the project can run, in both
//! perception modes, each as the `aprr eval` of that row into its own resumable run directory,
//! then `tables.md`, `tables.json` and `tables.png` (crate `aprr-tables`), and `timing.json`:
//! per row this invocation's wall seconds and its episodes' summed wall seconds (recorded with
//! each episode, so a resumed row still says what it cost), and both totals. Rows that differ
//! only in their last mile run as one pass that shares their exploration (`evaluate_shared`):
//! the same episodes as each row alone, its wall seconds the group's (`shared_with` names the
//! others), an episode's own wall seconds the shared steps and its row's.

use anyhow::{Context, Result, bail};
use aprr_eval::{EpisodeResult, evaluate, evaluate_shared, read_results};
use aprr_perception::PerceptionMode;
use aprr_sim::{HomeLibrary, SimConfig};
use aprr_tables::{
    ROWS, Row, RowRun, SeedRun, Tables, markdown, row_by_key, seed_spreads, update_results_page,
    write_tables,
};
use clap::Parser;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// The homes every row's evaluation runs in and the val episodes in them: generated once for
/// the whole command (the rows share the default simulator config; a row that changes it gets
/// its own).
type Homes = crate::cmd_eval::SharedInputs;

/// Arguments of `aprr reproduce`.
#[derive(Parser, Clone)]
pub struct Args {
    /// The paper's tables to reproduce.
    #[arg(long, value_delimiter = ',', default_values_t = [1u8, 2])]
    tables: Vec<u8>,
    /// Only these rows (keys, comma-separated: fbe, polo, uniteam, kuzhum, rule, rule-lm, rl,
    /// rl-lm, aprr, aprr-conf0.3, aprr-alpha30, aprr-explore, aprr-lambda1, rule-conf0.3,
    /// rule-lm-alpha30, rule-greedy-lm, fbe-lm). Default: every row of the tables but those on request
    /// (aprr-lambda1), which the tables then list as such.
    #[arg(long, value_delimiter = ',', conflicts_with = "all_rows")]
    rows: Option<Vec<String>>,
    /// Every row of the tables, those on request included.
    #[arg(long)]
    all_rows: bool,
    /// Output directory: `runs/<row>-<gt|det>/` per row, and the tables.
    #[arg(long)]
    out: PathBuf,
    /// The first N val episodes per row (400: the whole split; 100: the quick version).
    #[arg(long, default_value_t = 400)]
    episodes: usize,
    /// Worker threads: this many rows run at a time, one thread each (a single row: its
    /// evaluation's threads).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Retrain the learned part of each selected row that has one (the last mile) with seeds
    /// 0..N, evaluate each, and report the spread across seeds (0: the shipped weights only).
    #[arg(long, default_value_t = 0)]
    train_seeds: u64,
    /// Budget of each retraining in env steps, of each stage of a chain (the last mile: the
    /// policy, then its STOP head; default: each training config's).
    #[arg(long)]
    train_env_steps: Option<u64>,
    /// Start every row over: each run directory's old files move into its `previous-N/` (a
    /// run whose config or weights changed is otherwise refused, naming what differs).
    #[arg(long)]
    force_new: bool,
    /// Also rewrite the generated section of this results page (e.g. docs/RESULTS.md) with
    /// `tables.md`.
    #[arg(long)]
    update_results: Option<PathBuf>,
}

/// Whether `row` (selected) runs: a row on request only when named or with `--all-rows`.
fn requested(a: &Args, row: &Row) -> bool {
    !row.on_request || a.all_rows || a.rows.iter().flatten().any(|k| k == row.key)
}

/// Why a row on request did not run.
fn on_request_note(row: &Row) -> String {
    format!(
        "on request (`--rows ...,{}` or `--all-rows`): an ablation of ours, not a row of the paper",
        row.key
    )
}

/// The rows of `a`, in the catalogue's order (those on request that will not run included).
fn selected_rows(a: &Args) -> Result<Vec<&'static Row>> {
    for t in &a.tables {
        anyhow::ensure!(
            matches!(t, 1 | 2),
            "--tables {t}: the paper has Tables 1 and 2"
        );
    }
    let keys: Option<BTreeSet<&str>> = a
        .rows
        .as_ref()
        .map(|v| v.iter().map(String::as_str).collect());
    if let Some(keys) = &keys {
        for k in keys {
            if row_by_key(k).is_none() {
                let all: Vec<&str> = ROWS.iter().map(|r| r.key).collect();
                bail!("--rows: no row `{k}`; the rows are {}", all.join(", "));
            }
        }
    }
    Ok(ROWS
        .iter()
        .filter(|r| r.tables.iter().any(|t| a.tables.contains(t)))
        .filter(|r| keys.as_ref().is_none_or(|k| k.contains(r.key)))
        .collect())
}

/// The `aprr eval` arguments of `row` in `mode` (`resolve`: shipped files to their paths here;
/// `weights`: the retrained weights that replace the row's shipped ones).
fn eval_args(
    a: &Args,
    row: &Row,
    mode: PerceptionMode,
    out: &Path,
    resolve: bool,
    weights: Option<&Path>,
) -> Result<Vec<String>> {
    let mut v = vec!["aprr".to_string(), "eval".to_string()];
    for arg in row.args() {
        let retrained = row.retrain.filter(|t| t.weights == arg).and(weights);
        v.push(if let Some(w) = retrained {
            w.display().to_string()
        } else if resolve && row.needs.contains(&arg) {
            crate::shipped::shipped_file(arg)?.display().to_string()
        } else {
            arg.to_string()
        });
    }
    for (flag, value) in [
        ("--perception", mode.name().to_string()),
        ("--split", "val".to_string()),
        ("--episodes", a.episodes.to_string()),
        ("--threads", a.threads.to_string()),
        ("--out", out.display().to_string()),
    ] {
        v.push(flag.into());
        v.push(value);
    }
    if a.force_new && resolve {
        v.push("--force-new".into());
    }
    Ok(v)
}

/// A row's results (or why it cannot run) and its wall seconds (of its group, when it shares
/// its exploration).
type JobOutcome = (std::result::Result<Vec<EpisodeResult>, String>, f64);

/// The flags of `aprr eval` (each with a value) in which rows may differ and still share their
/// exploration: the last mile's, and the name.
const BRANCH_FLAGS: [&str; 7] = [
    "--last-mile",
    "--last-mile-checkpoint",
    "--last-mile-actions",
    "--last-mile-turn-deg",
    "--last-mile-hand-over",
    "--last-mile-confirm-m",
    "--name",
];

/// What rows that share their exploration have in common: their exploration's arguments and
/// the perception mode.
type ExplorationKey = (Vec<&'static str>, PerceptionMode);

/// The arguments of `row` that decide its exploration (the last mile's and the name left out).
fn exploration_args(row: &Row) -> Vec<&'static str> {
    let mut out = Vec::new();
    let mut args = row.args();
    while let Some(arg) = args.next() {
        if BRANCH_FLAGS.contains(&arg) {
            args.next();
        } else {
            out.push(arg);
        }
    }
    out
}

/// The jobs in groups that share their exploration (the same arguments apart from the last
/// mile, in the same mode; each group runs as one pass of `evaluate_shared`), longest first by
/// a rough cost (APRR's exploration about 3 times Rule*'s, an RL policy's 1.5 times; the order
/// changes only the wall time, never a result). A row that cannot run is a group of its own.
fn groups(jobs: &[(&Row, PerceptionMode)]) -> Vec<Vec<usize>> {
    let mut groups: Vec<(Option<ExplorationKey>, Vec<usize>)> = Vec::new();
    for (k, &(row, mode)) in jobs.iter().enumerate() {
        let key = unavailable(row)
            .is_none()
            .then(|| (exploration_args(row), mode));
        match groups.iter_mut().find(|(g, _)| key.is_some() && *g == key) {
            Some((_, members)) => members.push(k),
            None => groups.push((key, vec![k])),
        }
    }
    let cost = |members: &[usize]| {
        let args = exploration_args(jobs[members[0]].0);
        let agent = args.windows(2).find(|w| w[0] == "--agent").map(|w| w[1]);
        let explore = match agent {
            Some("aprr") => 3.0,
            Some("rl") => 1.5,
            _ => 1.0,
        };
        explore + 0.1 * (members.len() - 1) as f64
    };
    let mut out: Vec<Vec<usize>> = groups.into_iter().map(|(_, m)| m).collect();
    out.sort_by(|a, b| cost(b).total_cmp(&cost(a)));
    out
}

/// Runs every job, `--threads` groups at a time with one worker thread each (results do not
/// depend on the thread count, and no worker idles at the end of a group while another group
/// waits), printing a line per row as its group finishes. Returns the outcomes in the jobs'
/// order.
/// [`run_jobs`] on the jobs whose rows run ([`requested`]); the others' outcome says they are on
/// request.
fn run_requested_jobs(
    a: &Args,
    homes: &Homes,
    jobs: &[(&Row, PerceptionMode)],
) -> Result<Vec<JobOutcome>> {
    let to_run: Vec<_> = jobs
        .iter()
        .copied()
        .filter(|(r, _)| requested(a, r))
        .collect();
    let mut ran = run_jobs(a, homes, &to_run)?.into_iter();
    let mut outcomes = Vec::with_capacity(jobs.len());
    for (row, _) in jobs {
        outcomes.push(if requested(a, row) {
            ran.next().expect("one outcome per job run")
        } else {
            println!("{}: {}", row.name, on_request_note(row));
            (Err(on_request_note(row)), 0.0)
        });
    }
    Ok(outcomes)
}

fn run_jobs(a: &Args, homes: &Homes, jobs: &[(&Row, PerceptionMode)]) -> Result<Vec<JobOutcome>> {
    let groups = groups(jobs);
    let workers = a.threads.clamp(1, groups.len().max(1));
    let per_job = Args {
        threads: if workers > 1 { 1 } else { a.threads },
        ..a.clone()
    };
    let next = std::sync::atomic::AtomicUsize::new(0);
    let done = std::sync::atomic::AtomicUsize::new(0);
    let slots: Vec<std::sync::Mutex<Option<Result<JobOutcome>>>> =
        jobs.iter().map(|_| std::sync::Mutex::new(None)).collect();
    let store = |k: usize, outcome: Result<JobOutcome>| {
        *slots[k].lock().unwrap_or_else(|e| e.into_inner()) = Some(outcome);
    };
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    let g = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                    let Some(members) = groups.get(g) else {
                        break;
                    };
                    let rows: Vec<_> = members.iter().map(|&k| jobs[k]).collect();
                    match run_group(&per_job, homes, &rows) {
                        Ok(outcomes) => {
                            for (&k, (o, wall)) in members.iter().zip(outcomes) {
                                let n = done.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                                let (row, mode) = jobs[k];
                                println!(
                                    "[{}/{}] {} ({}): {} ({wall:.0} s)",
                                    n + 1,
                                    jobs.len(),
                                    row.name,
                                    mode.name(),
                                    describe(&o)
                                );
                                store(k, Ok((o, wall)));
                            }
                        }
                        Err(e) => {
                            let why = format!("{e:#}");
                            for &k in members {
                                store(k, Err(anyhow::anyhow!("{why}")));
                            }
                        }
                    }
                }
            });
        }
    });
    slots
        .into_iter()
        .map(|s| {
            s.into_inner()
                .unwrap_or_else(|e| e.into_inner())
                .expect("every job ran")
        })
        .collect()
}

/// One group of rows in one mode (rows that share their exploration): their results (or why
/// they cannot run here) and the group's wall seconds.
fn run_group(a: &Args, homes: &Homes, rows: &[(&Row, PerceptionMode)]) -> Result<Vec<JobOutcome>> {
    let t = Instant::now();
    if let [(row, _)] = rows
        && let Some(why) = unavailable(row)
    {
        return Ok(vec![(Err(why), t.elapsed().as_secs_f64())]);
    }
    let mut prepared = Vec::new();
    for &(row, mode) in rows {
        let out = a.out.join(format!("runs/{}", row.run_name(mode)));
        prepared.push(prepare_row(a, homes, row, mode, &out, None)?);
    }
    let configs: Vec<_> = prepared.iter().map(|p| p.config.clone()).collect();
    let first = &prepared[0];
    evaluate_shared(&configs, first.split.name(), &first.episodes)?;
    let wall = t.elapsed().as_secs_f64();
    prepared
        .iter()
        .map(|p| Ok((Ok(requested_results(p)?), wall)))
        .collect()
}

/// The results of `p`'s episodes in its run directory.
fn requested_results(p: &crate::cmd_eval::Prepared) -> Result<Vec<EpisodeResult>> {
    let wanted: BTreeSet<u32> = p.episodes.iter().map(|e| e.id.0).collect();
    let all = read_results(&p.config.out.join("episodes.jsonl"))?;
    Ok(all
        .into_iter()
        .filter(|r| wanted.contains(&r.episode))
        .collect())
}

/// A row's outcome in one line.
fn describe(outcome: &std::result::Result<Vec<EpisodeResult>, String>) -> String {
    match outcome {
        Ok(r) => format!(
            "SR {:.1}% on {} episodes",
            100.0 * r.iter().filter(|e| e.metrics.success).count() as f64 / r.len().max(1) as f64,
            r.len()
        ),
        Err(why) => format!("not available: {why}"),
    }
}

/// Runs `row` in `mode` (resuming its directory) and returns its first `episodes` results.
fn run_row(
    a: &Args,
    homes: &Homes,
    row: &Row,
    mode: PerceptionMode,
    out: &Path,
    weights: Option<&Path>,
) -> Result<Vec<EpisodeResult>> {
    let p = prepare_row(a, homes, row, mode, out, weights)?;
    evaluate(&p.config, p.split.name(), &p.episodes)?;
    requested_results(&p)
}

/// The evaluation of `row` in `mode` into `out` (with `weights` for its shipped ones), as
/// `aprr eval` of its arguments prepares it.
fn prepare_row(
    a: &Args,
    homes: &Homes,
    row: &Row,
    mode: PerceptionMode,
    out: &Path,
    weights: Option<&Path>,
) -> Result<crate::cmd_eval::Prepared> {
    let args = eval_args(a, row, mode, out, true, weights)?;
    let parsed = crate::cmd_eval::Args::try_parse_from(&args[1..])
        .with_context(|| format!("row {}: its arguments {:?}", row.key, &args[2..]))?;
    crate::cmd_eval::prepare(parsed, Some(homes))
}

/// Why `row` cannot run here (`None`: it can).
fn unavailable(row: &Row) -> Option<String> {
    if let Some(why) = row.missing {
        return Some(why.to_string());
    }
    row.needs
        .iter()
        .find(|n| crate::shipped::shipped_file(n).is_err())
        .map(|n| format!("{n} is not shipped yet"))
}

pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(
        (1..=400).contains(&a.episodes),
        "--episodes {}: the val split has 400 episodes (1..=400)",
        a.episodes
    );
    let rows = selected_rows(&a)?;
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output directory {}", a.out.display()))?;
    let start = Instant::now();
    let jobs: Vec<(&Row, PerceptionMode)> = rows
        .iter()
        .flat_map(|r| r.modes.iter().map(move |m| (*r, *m)))
        .collect();
    let homes = Homes::new(Arc::new(HomeLibrary::new(SimConfig::default())))?;
    let finished = run_requested_jobs(&a, &homes, &jobs)?;
    let run_dir_of = |&(row, mode): &(&Row, PerceptionMode)| format!("runs/{}", row.run_name(mode));
    let mut shared_with = vec![Vec::new(); jobs.len()];
    for members in groups(&jobs) {
        for &k in &members {
            shared_with[k] = members
                .iter()
                .filter(|&&o| o != k)
                .map(|&o| run_dir_of(&jobs[o]))
                .collect();
        }
    }
    let mut runs = Vec::new();
    let mut timing = serde_json::Map::new();
    let mut episode_wall_total = 0.0;
    for ((job, (outcome, wall)), shared) in jobs.iter().zip(finished).zip(shared_with) {
        let (row, mode) = *job;
        let run_dir = run_dir_of(job);
        let out = a.out.join(&run_dir);
        let command = eval_args(&a, row, mode, &out, false, None)?.join(" ");
        let episode_wall: f64 = outcome.iter().flatten().map(|r| r.wall_s).sum();
        episode_wall_total += episode_wall;
        timing.insert(
            run_dir.clone(),
            serde_json::json!({
                "wall_s": wall,
                "episode_wall_s": episode_wall,
                "shared_with": shared,
            }),
        );
        runs.push(RowRun {
            row,
            mode,
            run_dir,
            command,
            outcome,
        });
    }
    let seed_runs = retrain_rows(&a, &homes, &rows)?;
    let tables = Tables::build(a.episodes, &runs).with_seeds(seed_spreads(&seed_runs));
    write_tables(&a.out, &tables)?;
    if let Some(page) = &a.update_results {
        update_results_page(page, &markdown(&tables))?;
    }
    let total = start.elapsed().as_secs_f64();
    timing.insert("total".into(), total.into());
    timing.insert("episode_wall_s".into(), episode_wall_total.into());
    let timing_path = a.out.join("timing.json");
    std::fs::write(&timing_path, serde_json::to_string_pretty(&timing)? + "\n")
        .with_context(|| format!("writing {}", timing_path.display()))?;
    println!(
        "wrote {0}/tables.md, tables.json, tables.png, timing.json ({total:.0} s in all; the \
         rows' episodes took {episode_wall_total:.0} s, on whichever invocations ran them)",
        a.out.display()
    );
    Ok(())
}

/// Trains the chain `configs` with `seed`, each into `train/STEM-seedN` and each after the
/// first from the weights of the one before; returns the last weights and the chain's training
/// wall time.
fn train_chain(a: &Args, configs: &[&str], seed: u64) -> Result<(PathBuf, f64)> {
    let (mut weights, mut wall_s) = (None, 0.0);
    for config in configs {
        let stem = Path::new(config)
            .file_stem()
            .map_or("train".into(), |s| s.to_string_lossy().into_owned());
        let dir = a.out.join(format!("train/{stem}-seed{seed}"));
        let (w, s) = train_seed(a, config, seed, weights.as_deref(), &dir)?;
        (weights, wall_s) = (Some(w), wall_s + s);
    }
    let weights = weights.context("a retrained row names no training config")?;
    Ok((weights, wall_s))
}

/// Trains `config` with `seed` (from `init`, when given, instead of the config's
/// `init_weights`) into `dir` (kept: a finished run is reused, an interrupted one
/// resumed) and returns its weights and the training's wall time, gathering of start states
/// included, of the invocation that finished it (`dir/wall_s.txt`).
fn train_seed(
    a: &Args,
    config: &str,
    seed: u64,
    init: Option<&Path>,
    dir: &Path,
) -> Result<(PathBuf, f64)> {
    let model = dir.join("model.safetensors");
    let wall_file = dir.join("wall_s.txt");
    if !model.exists() || !wall_file.exists() {
        let mut args = vec!["train".to_string()];
        if dir.join("checkpoint").exists() {
            args.push("--resume".into());
        } else {
            args.push("--config".into());
            args.push(crate::shipped::shipped_file(config)?.display().to_string());
        }
        for (flag, value) in [
            ("--out", dir.display().to_string()),
            ("--seed", seed.to_string()),
            ("--threads", a.threads.to_string()),
        ] {
            args.push(flag.into());
            args.push(value);
        }
        if let Some(w) = init.filter(|_| !dir.join("checkpoint").exists()) {
            args.push("--init-weights".into());
            args.push(w.display().to_string());
        }
        if let Some(n) = a.train_env_steps {
            args.push("--total-env-steps".into());
            args.push(n.to_string());
        }
        println!("training {config} with seed {seed} into {}", dir.display());
        let t = Instant::now();
        crate::cmd_train::run(crate::cmd_train::Args::try_parse_from(&args)?)?;
        std::fs::write(&wall_file, format!("{}\n", t.elapsed().as_secs_f64()))
            .with_context(|| format!("writing {}", wall_file.display()))?;
    }
    let text = std::fs::read_to_string(&wall_file)
        .with_context(|| format!("reading {}", wall_file.display()))?;
    Ok((model, text.trim().parse().unwrap_or(f64::NAN)))
}

/// `--train-seeds`: every selected row with a learned part, retrained per seed and evaluated.
fn retrain_rows(a: &Args, homes: &Homes, rows: &[&'static Row]) -> Result<Vec<SeedRun>> {
    let mut out = Vec::new();
    if a.train_seeds == 0 {
        return Ok(out);
    }
    for row in rows {
        let Some(retrain) = row.retrain else {
            continue;
        };
        if unavailable(row).is_some() {
            continue;
        }
        for seed in 0..a.train_seeds {
            let (weights, train_wall_s) = train_chain(a, retrain.configs, seed)?;
            for mode in row.modes {
                let run = a
                    .out
                    .join(format!("runs/{}-seed{seed}", row.run_name(*mode)));
                let results = run_row(a, homes, row, *mode, &run, Some(&weights))?;
                println!(
                    "{} ({}), seed {seed}: SR {:.1}%",
                    row.name,
                    mode.name(),
                    100.0 * results.iter().filter(|e| e.metrics.success).count() as f64
                        / results.len().max(1) as f64
                );
                out.push(SeedRun {
                    row,
                    mode: *mode,
                    seed,
                    train_wall_s,
                    results,
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_tables::ROWS;

    #[test]
    fn a_row_without_its_files_or_its_agent_is_not_available_and_says_why() {
        let rule = ROWS.iter().find(|r| r.key == "rule").unwrap();
        assert_eq!(unavailable(rule), None);
        let unshipped = Row {
            needs: &["models/never_shipped.safetensors"],
            ..*rule
        };
        assert_eq!(
            unavailable(&unshipped).as_deref(),
            Some("models/never_shipped.safetensors is not shipped yet")
        );
        let missing = Row {
            missing: Some("its agent is not built yet"),
            ..*rule
        };
        assert_eq!(
            unavailable(&missing).as_deref(),
            Some("its agent is not built yet")
        );
        let line = describe(&Err(unavailable(&missing).unwrap()));
        assert_eq!(line, "not available: its agent is not built yet");
    }

    /// The lambda-1 ablation runs only when named or with `--all-rows`; it is still selected (so
    /// the tables list it, as on request); every other row runs by default.
    #[test]
    fn a_row_on_request_runs_only_when_asked_for() {
        let args = |extra: &[&str]| {
            let mut v = vec!["reproduce", "--out", "x"];
            v.extend_from_slice(extra);
            Args::try_parse_from(v).unwrap()
        };
        let lambda1 = row_by_key("aprr-lambda1").unwrap();
        let by_default = args(&[]);
        let selected = selected_rows(&by_default).unwrap();
        assert!(selected.iter().any(|r| r.key == lambda1.key));
        for r in ROWS {
            assert_eq!(requested(&by_default, r), !r.on_request, "{}", r.key);
        }
        assert_eq!(
            ROWS.iter().filter(|r| r.on_request).count(),
            1,
            "only lambda 1 is on request"
        );
        assert!(requested(&args(&["--rows", "rule,aprr-lambda1"]), lambda1));
        assert!(!requested(&args(&["--rows", "rule"]), lambda1));
        assert!(requested(&args(&["--all-rows"]), lambda1));
        assert!(
            Args::try_parse_from(["reproduce", "--out", "x", "--all-rows", "--rows", "rule"])
                .is_err()
        );
        assert!(describe(&Err(on_request_note(lambda1))).contains("--rows ...,aprr-lambda1"));
    }

    /// Rows that differ only in the last mile share a pass, in each mode apart; the threshold,
    /// a fixed lambda or another agent is another exploration. APRR's groups come first.
    #[test]
    fn rows_that_differ_in_the_last_mile_alone_share_their_exploration() {
        let jobs: Vec<(&Row, PerceptionMode)> = ROWS
            .iter()
            .flat_map(|r| r.modes.iter().map(move |m| (r, *m)))
            .collect();
        let named: Vec<Vec<String>> = groups(&jobs)
            .iter()
            .map(|g| g.iter().map(|&k| jobs[k].0.run_name(jobs[k].1)).collect())
            .collect();
        let group_of = |name: &str| named.iter().find(|g| g.iter().any(|n| n == name)).unwrap();
        assert_eq!(
            group_of("rule-gt"),
            &[
                "rule-gt",
                "rule-lm-gt",
                "rule-lm-alpha30-gt",
                "rule-greedy-lm-gt"
            ]
        );
        assert_eq!(
            group_of("rule-det"),
            &["rule-det", "rule-lm-det", "rule-greedy-lm-det"]
        );
        assert_eq!(group_of("rl-det"), &["rl-det", "rl-lm-det"]);
        assert_eq!(group_of("fbe-gt"), &["fbe-gt", "fbe-lm-gt"]);
        assert_eq!(
            group_of("aprr-gt"),
            &["aprr-gt", "aprr-alpha30-gt", "aprr-explore-gt"]
        );
        for alone in [
            "aprr-conf0.3-det",
            "aprr-lambda1-gt",
            "rule-conf0.3-det",
            "kuzhum-gt",
        ] {
            assert_eq!(group_of(alone), &[alone]);
        }
        assert_eq!(named.iter().map(Vec::len).sum::<usize>(), jobs.len());
        assert!(named[0][0].starts_with("aprr"), "{named:?}");
    }

    #[test]
    fn the_rows_help_names_every_row_of_the_catalogue() {
        use clap::CommandFactory;
        let command = Args::command();
        let rows = command
            .get_arguments()
            .find(|a| a.get_id() == "rows")
            .and_then(|a| a.get_help())
            .map(|h| h.to_string())
            .unwrap();
        let named: Vec<&str> = rows
            .split(|c: char| c == ',' || c == ':' || c == '(' || c == ')' || c.is_whitespace())
            .collect();
        for row in ROWS {
            assert!(named.contains(&row.key), "{} missing from: {rows}", row.key);
        }
    }
}

//! `evaluate`: an agent and a perception mode over an episode set, in parallel, resumable.
//!
//! Results are appended to `OUT/episodes.jsonl` one line per finished episode, in episode order
//! whatever the thread count (a finished episode waits until those before it are written), so
//! runs with different thread counts give identical files apart from wall times. A second call
//! on the same directory skips the episodes already there: an interrupted evaluation loses at
//! most the episodes in flight. `summary.json` and `report.md` are written at the end.

use crate::episode_result::EpisodeResult;
use crate::error::{EvalError, EvalResult, io_error};
use crate::report::{Summary, markdown_table, summarize};
use crate::run_episode::run_episode;
use crate::viz::write_viz;
use aprr_agent::{Agent, AgentKind, RuleAgent, RuleConfig};
use aprr_policy::{ActionSelection, RlAgent};
use aprr_sim::{Env, Episode, HomeLibrary, SimConfig};
use aprr_sim_perception::{PerceptionConfig, make_perception};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

/// What to evaluate and where to write it.
#[derive(Clone, Debug)]
pub struct EvalConfig {
    /// The agent.
    pub agent: AgentKind,
    /// Rule* / FBE parameters (FBE uses `RuleConfig::fbe()` when this is the default).
    pub rule: RuleConfig,
    /// The RL agent's checkpoint (for `AgentKind::Rl`; default `models/rl_star.safetensors`).
    pub checkpoint: PathBuf,
    /// How the RL agent picks its action from the policy's distribution.
    pub rl_actions: ActionSelection,
    /// Perception.
    pub perception: PerceptionConfig,
    /// The simulator (its `episode.max_steps` is the step limit, 800 by default).
    pub sim: SimConfig,
    /// Worker threads (each with its own environment, detector and agent).
    pub threads: usize,
    /// Output directory.
    pub out: PathBuf,
    /// Episodes (of the requested list, in order) to draw pictures of.
    pub viz: usize,
    /// Show a progress bar (on a terminal).
    pub progress: bool,
}

/// The agent's display name (as in the paper's tables).
fn agent_name(kind: AgentKind) -> &'static str {
    match kind {
        AgentKind::Fbe => "FBE",
        AgentKind::Rule => "Rule*",
        AgentKind::Rl => "RL*",
    }
}

fn make_agent(config: &EvalConfig) -> EvalResult<Box<dyn Agent>> {
    let rule = match config.agent {
        AgentKind::Rl => {
            if !config.checkpoint.exists() {
                return Err(EvalError::Invalid(format!(
                    "{}: no such RL checkpoint (the shipped RL* is models/rl_star.safetensors, \
                     relative to the repository root; or pass --checkpoint PATH, e.g. the \
                     model.safetensors that `aprr train` writes)",
                    config.checkpoint.display()
                )));
            }
            let agent = RlAgent::from_checkpoint(&config.checkpoint, config.rl_actions)
                .map_err(|e| EvalError::Invalid(e.to_string()))?;
            return Ok(Box::new(agent));
        }
        AgentKind::Rule => config.rule.clone(),
        AgentKind::Fbe => RuleConfig {
            map: config.rule.map.clone(),
            planner: config.rule.planner.clone(),
            ..RuleConfig::fbe()
        },
    };
    Ok(Box::new(RuleAgent::new(rule)?))
}

/// Reads `episodes.jsonl`; a truncated last line (an interrupted write) is dropped.
pub fn read_results(path: &Path) -> EvalResult<Vec<EpisodeResult>> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io_error(path)(e)),
    };
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut out = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        match serde_json::from_str::<EpisodeResult>(l) {
            Ok(r) => out.push(r),
            Err(_) if i + 1 == lines.len() => {}
            Err(e) => {
                return Err(EvalError::Invalid(format!(
                    "{}:{}: not an episode result: {e}",
                    path.display(),
                    i + 1
                )));
            }
        }
    }
    Ok(out)
}

/// Rewrites the results file with exactly `results` (drops a truncated tail).
fn rewrite(path: &Path, results: &[EpisodeResult]) -> EvalResult<()> {
    let mut text = String::new();
    for r in results {
        text.push_str(&serde_json::to_string(r).expect("results serialise"));
        text.push('\n');
    }
    std::fs::write(path, text).map_err(io_error(path))
}

/// Evaluates `config` on `episodes` (validated: at least one) and returns the summary.
pub fn evaluate(config: &EvalConfig, split: &str, episodes: &[Episode]) -> EvalResult<Summary> {
    if episodes.is_empty() {
        return Err(EvalError::Invalid("no episodes to evaluate".into()));
    }
    if config.threads == 0 {
        return Err(EvalError::Invalid("threads must be at least 1".into()));
    }
    std::fs::create_dir_all(&config.out).map_err(io_error(&config.out))?;
    let results_path = config.out.join("episodes.jsonl");
    let mut done = read_results(&results_path)?;
    let requested: BTreeSet<u32> = episodes.iter().map(|e| e.id.0).collect();
    done.retain(|r| requested.contains(&r.episode));
    rewrite(&results_path, &done)?;
    let done_ids: BTreeSet<u32> = done.iter().map(|r| r.episode).collect();
    let pending: Vec<(usize, Episode)> = episodes
        .iter()
        .copied()
        .enumerate()
        .filter(|(_, e)| !done_ids.contains(&e.id.0))
        .collect();
    // Fail early on a bad agent or perception, before any thread starts.
    make_agent(config)?;
    make_perception(&config.perception)?;

    let started = Instant::now();
    let library = Arc::new(HomeLibrary::new(config.sim.clone()));
    let bar = progress_bar(config, episodes.len() as u64, done.len() as u64);
    let mut file = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(&results_path)
        .map_err(io_error(&results_path))?;
    let (tx, rx) = std::sync::mpsc::channel::<(usize, EvalResult<EpisodeResult>)>();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads)
        .build()
        .map_err(|e| EvalError::Invalid(e.to_string()))?;
    let worker_config = config.clone();
    let jobs = pending.clone();
    let worker = std::thread::spawn(move || {
        pool.install(|| {
            jobs.par_iter().for_each_init(
                || {
                    let env = Env::new(library.clone());
                    (
                        env,
                        make_perception(&worker_config.perception),
                        make_agent(&worker_config),
                    )
                },
                |(env, detector, agent), &(order, episode)| {
                    let result = match (detector, agent) {
                        (Ok(d), Ok(a)) => {
                            run_one(env, d.as_mut(), a.as_mut(), &episode, &worker_config, order)
                        }
                        _ => Err(EvalError::Invalid(
                            "could not build the detector or the agent".into(),
                        )),
                    };
                    // The receiver only goes away on an error, when the results no longer matter.
                    let _ = tx.send((order, result));
                },
            )
        })
    });
    // Write in episode order: hold results until all before them are in.
    let mut waiting: BTreeMap<usize, EpisodeResult> = BTreeMap::new();
    let mut next = 0;
    let mut first_error = None;
    for (order, result) in rx {
        match result {
            Ok(r) => {
                waiting.insert(order, r);
            }
            Err(e) => {
                first_error.get_or_insert(e);
                continue;
            }
        }
        while next < pending.len() && waiting.contains_key(&pending[next].0) {
            let r = waiting.remove(&pending[next].0).expect("present");
            writeln!(
                file,
                "{}",
                serde_json::to_string(&r).expect("results serialise")
            )
            .map_err(io_error(&results_path))?;
            file.flush().map_err(io_error(&results_path))?;
            done.push(r);
            next += 1;
            bar.inc(1);
        }
    }
    worker
        .join()
        .map_err(|_| EvalError::Invalid("an evaluation worker panicked".into()))?;
    bar.finish_and_clear();
    if let Some(e) = first_error {
        return Err(e);
    }
    done.sort_by_key(|r| r.episode);
    let summary = summarize(
        agent_name(config.agent),
        config.perception.mode.name(),
        split,
        &done,
        started.elapsed().as_secs_f64(),
    );
    write_summary(&config.out, &summary)?;
    Ok(summary)
}

fn run_one(
    env: &mut Env,
    detector: &mut dyn aprr_sim_perception::SimPerception,
    agent: &mut dyn Agent,
    episode: &Episode,
    config: &EvalConfig,
    order: usize,
) -> EvalResult<EpisodeResult> {
    let keep = if order < config.viz { 8 } else { 0 };
    let (result, trajectory) = run_episode(env, detector, agent, episode, keep)?;
    if order < config.viz {
        write_viz(&config.out, env, episode, &trajectory, agent.semantic_map())?;
    }
    Ok(result)
}

fn progress_bar(config: &EvalConfig, total: u64, done: u64) -> ProgressBar {
    let bar = if config.progress {
        ProgressBar::new(total)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} episodes, {elapsed} elapsed, ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(format!(
        "{} + {}",
        agent_name(config.agent),
        config.perception.mode.name()
    ));
    bar.set_position(done);
    bar
}

fn write_summary(out: &Path, summary: &Summary) -> EvalResult<()> {
    let path = out.join("summary.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(summary).expect("summary serialises"),
    )
    .map_err(io_error(&path))?;
    let report = format!(
        "# {} with {} perception on {} ({} episodes)\n\n{}\nEnd reasons: {}\n",
        summary.agent,
        summary.perception,
        summary.split,
        summary.episodes,
        markdown_table(std::slice::from_ref(summary)),
        summary
            .end_reasons
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let path = out.join("report.md");
    std::fs::write(&path, report).map_err(io_error(&path))
}

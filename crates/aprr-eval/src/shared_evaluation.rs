//! `evaluate_shared`: several evaluations that differ only in their last mile, in one pass. Each
//! episode's exploration runs once and branches at each last mile's hand-over
//! ([`run_episode_branches`]); every run directory gets what [`evaluate`](crate::evaluate) of its
//! config alone writes (wall times aside), resumed and summarised the same way.

use crate::episode_result::EpisodeResult;
use crate::error::{EvalError, EvalResult, io_error};
use crate::evaluation::{
    EvalConfig, agent_name, make_agent, make_last_mile, open_run_dir, read_results_file, rewrite,
    rule_config, write_summary,
};
use crate::report::{Summary, summarize};
use crate::run_episode::{LastMileRun, run_episode_branches};
use crate::run_manifest::RunManifest;
use crate::viz::write_viz;
use aprr_agent::{Agent, LastMile};
use aprr_run_dir::RunLock;
use aprr_sim::{Env, Episode, HomeLibrary};
use aprr_sim_perception::{SimPerception, make_perception};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// One evaluation's run directory while the pass writes into it.
struct RunOut {
    manifest: RunManifest,
    _lock: RunLock,
    results_path: PathBuf,
    file: File,
    /// Every finished episode of the file, requested now or not, and those of this pass.
    done: Vec<EpisodeResult>,
    /// The pass's jobs (their order numbers) this evaluation needs, in episode order.
    pending: Vec<usize>,
    /// Results that wait for those before them.
    waiting: BTreeMap<usize, EpisodeResult>,
    /// How many of `pending` are written.
    written: usize,
    /// Episodes of the request already in the file before this pass.
    already: usize,
}

/// One episode of the pass and the evaluations that need it.
#[derive(Clone)]
struct Job {
    /// Its place among the jobs.
    order: usize,
    /// The episode's place in the request.
    index: usize,
    episode: Episode,
    needed: Vec<usize>,
}

/// Evaluates `configs` on `episodes` in one pass and returns their summaries in order. The
/// configs must share the exploration: the agent, its checkpoint and settings, the perception,
/// the simulator and the thread count (those of the first are used); they differ in the last
/// mile, the name and the output directory. A single config is [`evaluate`](crate::evaluate).
pub fn evaluate_shared(
    configs: &[EvalConfig],
    split: &str,
    episodes: &[Episode],
) -> EvalResult<Vec<Summary>> {
    validate(configs, episodes)?;
    let mut outs = Vec::new();
    for config in configs {
        outs.push(open_out(config, split, episodes)?);
    }
    let jobs = jobs_of(&mut outs, episodes);
    let started = Instant::now();
    let first = &configs[0];
    let bar = progress_bar(
        configs,
        episodes.len() as u64,
        (episodes.len() - jobs.len()) as u64,
    );
    let line_every = (episodes.len() / 20).max(1);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, EvalResult<Vec<EpisodeResult>>)>();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(first.threads)
        .build()
        .map_err(|e| EvalError::Invalid(e.to_string()))?;
    let worker_configs = configs.to_vec();
    let worker_jobs = jobs.clone();
    let worker = std::thread::spawn(move || {
        let library = worker_configs[0]
            .homes
            .clone()
            .unwrap_or_else(|| Arc::new(HomeLibrary::new(worker_configs[0].sim.clone())));
        pool.install(|| {
            worker_jobs.par_iter().for_each_init(
                || Worker::new(&library, &worker_configs),
                |worker, job| {
                    let result = worker.run(job, &worker_configs);
                    // The receiver only goes away on an error, when the results no longer matter.
                    let _ = tx.send((job.order, result));
                },
            )
        })
    });
    let mut first_error = None;
    for (order, result) in rx {
        let results = match result {
            Ok(r) => r,
            Err(e) => {
                first_error.get_or_insert(e);
                continue;
            }
        };
        for (&c, r) in jobs[order].needed.iter().zip(results) {
            outs[c].waiting.insert(order, r);
            let written = write_ready(&mut outs[c])?;
            // No terminal (a batch job): a plain line now and then shows it is alive.
            if let Some((from, finished)) = written.filter(|_| !first.progress)
                && (from..=finished).any(|k| k.is_multiple_of(line_every) || k == episodes.len())
            {
                eprintln!(
                    "{} + {}: {finished}/{} episodes, {:.0} s",
                    agent_name(&configs[c]),
                    configs[c].perception.mode.name(),
                    episodes.len(),
                    started.elapsed().as_secs_f64()
                );
            }
        }
        bar.inc(1);
    }
    worker
        .join()
        .map_err(|_| EvalError::Invalid("an evaluation worker panicked".into()))?;
    bar.finish_and_clear();
    if let Some(e) = first_error {
        return Err(e);
    }
    let wall = started.elapsed().as_secs_f64();
    configs
        .iter()
        .zip(outs)
        .map(|(config, out)| summarise(config, out, split, episodes, wall))
        .collect()
}

/// The request is one the pass can run: episodes, threads, and configs that share their
/// exploration.
fn validate(configs: &[EvalConfig], episodes: &[Episode]) -> EvalResult<()> {
    let Some(first) = configs.first() else {
        return Err(EvalError::Invalid("no evaluation to run".into()));
    };
    if episodes.is_empty() {
        return Err(EvalError::Invalid("no episodes to evaluate".into()));
    }
    if first.threads == 0 {
        return Err(EvalError::Invalid("threads must be at least 1".into()));
    }
    if let Some(homes) = &first.homes
        && homes.config() != &first.sim
    {
        return Err(EvalError::Invalid(
            "the homes passed in were built from another simulator config".into(),
        ));
    }
    let requested: BTreeSet<u32> = episodes.iter().map(|e| e.id.0).collect();
    if requested.len() != episodes.len() {
        return Err(EvalError::Invalid(
            "the episode list names an episode id twice".into(),
        ));
    }
    if configs.len() > 1 {
        let outs: BTreeSet<&PathBuf> = configs.iter().map(|c| &c.out).collect();
        if outs.len() != configs.len() {
            return Err(EvalError::Invalid(
                "two of the evaluations write into one directory".into(),
            ));
        }
        for c in configs {
            if c.external.is_some() || c.viz > 0 {
                return Err(EvalError::Invalid(format!(
                    "{}: an outside agent or pictures need the evaluation alone",
                    c.out.display()
                )));
            }
            if exploration_of(c) != exploration_of(first) {
                return Err(EvalError::Invalid(format!(
                    "{} and {} do not share their exploration (agent, checkpoint, perception, \
                     simulator or threads differ): evaluate them apart",
                    first.out.display(),
                    c.out.display()
                )));
            }
        }
    }
    Ok(())
}

/// What decides a config's exploration, for comparison.
fn exploration_of(c: &EvalConfig) -> String {
    format!(
        "{:?} {:?} {:?} {:?} {} {:?} {:?} {:?} {}",
        c.agent,
        c.rule,
        c.checkpoint,
        c.rl_actions,
        c.action_seed,
        c.perception,
        c.sim,
        c.lambda,
        c.threads
    )
}

/// Validates `config`'s agent, last mile and perception, opens (locks, checks, resumes) its run
/// directory and finds which of `episodes` it still needs.
fn open_out(config: &EvalConfig, split: &str, episodes: &[Episode]) -> EvalResult<RunOut> {
    // Validate everything before touching the directory: a bad agent, checkpoint or perception
    // leaves it as it was.
    make_agent(config)?;
    make_last_mile(config)?;
    config
        .last_mile_config
        .validate()
        .map_err(|e| EvalError::Invalid(e.to_string()))?;
    make_perception(&config.perception)?;
    let manifest = RunManifest::of(config, split, rule_config(config).as_ref())?;
    let lock = open_run_dir(config, &manifest)?;
    let results_path = config.out.join("episodes.jsonl");
    let (done, truncated) = read_results_file(&results_path)?;
    if truncated {
        rewrite(&results_path, &done)?;
    }
    let done_ids: BTreeSet<u32> = done.iter().map(|r| r.episode).collect();
    let pending: Vec<usize> = episodes
        .iter()
        .enumerate()
        .filter(|(_, e)| !done_ids.contains(&e.id.0))
        .map(|(k, _)| k)
        .collect();
    let file = std::fs::OpenOptions::new()
        .append(true)
        .create(true)
        .open(&results_path)
        .map_err(io_error(&results_path))?;
    Ok(RunOut {
        manifest,
        _lock: lock,
        results_path,
        file,
        done,
        already: episodes.len() - pending.len(),
        pending,
        waiting: BTreeMap::new(),
        written: 0,
    })
}

/// The episodes some evaluation still needs, in episode order; `pending` of each out becomes
/// the jobs' order numbers.
fn jobs_of(outs: &mut [RunOut], episodes: &[Episode]) -> Vec<Job> {
    let mut jobs = Vec::new();
    for (k, episode) in episodes.iter().enumerate() {
        let needed: Vec<usize> = (0..outs.len())
            .filter(|&c| outs[c].pending.contains(&k))
            .collect();
        if !needed.is_empty() {
            jobs.push(Job {
                order: jobs.len(),
                index: k,
                episode: *episode,
                needed,
            });
        }
    }
    for (c, out) in outs.iter_mut().enumerate() {
        out.pending = jobs
            .iter()
            .filter(|j| j.needed.contains(&c))
            .map(|j| j.order)
            .collect();
    }
    jobs
}

/// Appends the results of `out` that are next in episode order; when it wrote any, how many of
/// the request's episodes were finished after the first and after the last of them.
fn write_ready(out: &mut RunOut) -> EvalResult<Option<(usize, usize)>> {
    let from = out.already + out.written + 1;
    let mut wrote = false;
    while let Some(&order) = out.pending.get(out.written) {
        let Some(r) = out.waiting.remove(&order) else {
            break;
        };
        let line = serde_json::to_string(&r).expect("results serialise");
        writeln!(out.file, "{line}").map_err(io_error(&out.results_path))?;
        out.file.flush().map_err(io_error(&out.results_path))?;
        out.done.push(r);
        out.written += 1;
        wrote = true;
    }
    Ok(wrote.then_some((from, out.already + out.written)))
}

/// The summary of the requested episodes (others finished earlier stay in the file), written
/// beside them.
fn summarise(
    config: &EvalConfig,
    out: RunOut,
    split: &str,
    episodes: &[Episode],
    wall: f64,
) -> EvalResult<Summary> {
    let requested: BTreeSet<u32> = episodes.iter().map(|e| e.id.0).collect();
    let mut done = out.done;
    done.retain(|r| requested.contains(&r.episode));
    done.sort_by_key(|r| r.episode);
    let mut summary = summarize(
        &agent_name(config),
        config.perception.mode.name(),
        split,
        &done,
        wall,
    );
    summary.run = Some(out.manifest);
    write_summary(&config.out, &summary)?;
    Ok(summary)
}

/// A worker thread's environment, detector, exploration agent and one last mile per config.
/// A worker's detector and exploration agent.
type WorkerParts = (Box<dyn SimPerception>, Box<dyn Agent>);

struct Worker {
    env: Env,
    parts: EvalResult<WorkerParts>,
    last_miles: Vec<Option<Box<dyn LastMile>>>,
}

impl Worker {
    fn new(library: &Arc<HomeLibrary>, configs: &[EvalConfig]) -> Self {
        let first = &configs[0];
        let parts = make_perception(&first.perception)
            .map_err(EvalError::from)
            .and_then(|d| Ok((d, make_agent(first)?)));
        let last_miles: EvalResult<Vec<_>> = configs.iter().map(make_last_mile).collect();
        let (parts, last_miles) = match last_miles {
            Ok(l) => (parts, l),
            Err(e) => (Err(e), Vec::new()),
        };
        let mut env = Env::new(library.clone());
        env.set_rgb(needs_rgb(configs, &parts));
        Self {
            env,
            parts,
            last_miles,
        }
    }

    /// Runs `job`'s episode for the configs that need it; their results in that order.
    fn run(&mut self, job: &Job, configs: &[EvalConfig]) -> EvalResult<Vec<EpisodeResult>> {
        let Ok((detector, agent)) = self.parts.as_mut() else {
            return Err(EvalError::Invalid(
                "could not build the detector or the agent".into(),
            ));
        };
        let mut branches: Vec<Option<LastMileRun<'_>>> = self
            .last_miles
            .iter_mut()
            .enumerate()
            .filter(|(c, _)| job.needed.contains(c))
            .map(|(c, lm)| {
                lm.as_mut().map(|agent| LastMileRun {
                    agent: &mut **agent,
                    config: &configs[c].last_mile_config,
                })
            })
            .collect();
        // Pictures (one config only): the last frames of the episodes drawn.
        let viz = configs.len() == 1 && job.index < configs[0].viz;
        let keep = if viz { 8 } else { 0 };
        let results = run_episode_branches(
            &mut self.env,
            detector.as_mut(),
            agent.as_mut(),
            &mut branches,
            &job.episode,
            keep,
            &mut |_, _| Ok(()),
        )?;
        if viz && let Some((result, trajectory)) = results.first() {
            let hand_over = result.exploration_stop.map(|s| s.step);
            write_viz(
                &configs[0].out,
                &self.env,
                &job.episode,
                trajectory,
                agent.semantic_map(),
                hand_over,
                agent.lambda_trace(),
            )?;
        }
        Ok(results.into_iter().map(|(r, _)| r).collect())
    }
}

/// Whether anything in this pass reads the frames' colour: an image detector, an outside agent
/// (it is handed the whole observation) or the pictures. Otherwise the simulator skips shading,
/// which changes no episode (only `rgb` is left black).
fn needs_rgb(configs: &[EvalConfig], parts: &EvalResult<WorkerParts>) -> bool {
    let detector_reads = parts.as_ref().map_or(true, |(d, _)| d.reads_rgb());
    detector_reads || configs.iter().any(|c| c.external.is_some() || c.viz > 0)
}

/// A bar on a terminal (hidden otherwise) over the pass's episodes.
fn progress_bar(configs: &[EvalConfig], total: u64, done: u64) -> ProgressBar {
    let first = &configs[0];
    let bar = if first.progress {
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
    let names: Vec<String> = configs.iter().map(agent_name).collect();
    bar.set_message(format!(
        "{} + {}",
        names.join(", "),
        first.perception.mode.name()
    ));
    bar.set_position(done);
    bar
}

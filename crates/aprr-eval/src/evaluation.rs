//! `evaluate`: an agent and a perception mode over an episode set, in parallel, resumable.
//!
//! Results are appended to `OUT/episodes.jsonl` one line per finished episode, in episode order
//! whatever the thread count (a finished episode waits until those before it are written), so
//! runs with different thread counts give identical files apart from wall times. A second call
//! on the same directory skips the episodes already there: an interrupted evaluation loses at
//! most the episodes in flight. Before anything is written, everything is validated (agent,
//! checkpoint, perception), the directory is locked (one process at a time) and the run's
//! manifest (`run.json`) is checked against the one there: a different agent, split, config or
//! checkpoint is refused, naming the fields (`force_new` moves the old files aside). Finished
//! episodes are never deleted: a smaller request summarises its own subset. `summary.json` and
//! `report.md` (with the manifest) are written at the end; every rewrite is atomic.

use crate::episode_result::EpisodeResult;
use crate::error::{EvalError, EvalResult, io_error};
use crate::report::{Summary, markdown_table};
use crate::run_manifest::RunManifest;
use crate::shared_evaluation::evaluate_shared;
use crate::shipped::{LAST_MILE, POLO_PRIOR, RL_STAR, shipped_checkpoint};
use aprr_agent::{
    Agent, AgentKind, GreedyConfig, GreedyLastMile, LastMile, LastMileConfig, LastMileKind,
    RuleAgent, RuleConfig,
};
use aprr_policy::{ActionSelection, AprrAgent, LambdaMode, RlAgent};
use aprr_run_dir::{RunLock, atomic_write, move_aside};
use aprr_sim::{Episode, HomeLibrary, SimConfig};
use aprr_sim_perception::PerceptionConfig;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The files of a run directory that `force_new` moves aside.
const RUN_FILES: [&str; 5] = [
    "run.json",
    "episodes.jsonl",
    "summary.json",
    "report.md",
    "viz",
];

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
    /// Replicates of a sampling agent (RL*, APRR): mixed into each episode's action stream; 0
    /// (the default) is the stream of the episode's goal alone, as always. Refused for an agent
    /// that draws nothing at random.
    pub action_seed: u64,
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
    /// Where the episodes come from (`val`, `train from seed 0`, an episode file and its hash),
    /// for the manifest.
    pub episode_source: String,
    /// The binary's version and git commit, for the manifest.
    pub binary: String,
    /// Start over: move the directory's old run files aside (into `previous-N/`) instead of
    /// resuming.
    pub force_new: bool,
    /// The last mile after the exploration agent's STOP (`None`: none).
    pub last_mile: LastMileKind,
    /// Its turn angle and step budget.
    pub last_mile_config: LastMileConfig,
    /// The `greedy-confidence` last mile's parameters.
    pub greedy: GreedyConfig,
    /// The learned last mile's checkpoint (`LastMileKind::Learned`; default
    /// `models/last_mile.safetensors`).
    pub last_mile_checkpoint: PathBuf,
    /// How the learned last mile turns its distribution into an action (`auto`: its STOP head at
    /// 0.5 and otherwise the most probable move when it has a head, else the most probable
    /// action).
    pub last_mile_actions: ActionSelection,
    /// PoLo's object-location prior (`AgentKind::Polo`; default `models/polo_prior.json`).
    pub polo_prior: PathBuf,
    /// APRR: where lambda comes from (the Decision Net, or fixed for the ablations).
    pub lambda: LambdaMode,
    /// The method's name in summaries and tables (`None`: from the agent and the last mile,
    /// e.g. `Rule* + L-M`; a Rule* config such as UniTeam's names itself).
    pub name: Option<String>,
    /// An agent from outside the built-in ones (a Python agent): when set it replaces `agent`.
    pub external: Option<ExternalAgent>,
    /// The homes to run in (`None`: generated for this evaluation from `sim`). A caller that
    /// already holds them (to draw the episodes, or for several evaluations) passes its library so
    /// each home is generated once; it must have been built from `sim`.
    pub homes: Option<Arc<HomeLibrary>>,
}

/// An agent the caller builds (one per worker thread), named in the run manifest as
/// `external:NAME`.
#[derive(Clone)]
pub struct ExternalAgent {
    /// Its name (a Python agent's class name).
    pub name: String,
    /// Builds one.
    pub make: std::sync::Arc<dyn Fn() -> EvalResult<Box<dyn Agent>> + Send + Sync>,
}

impl EvalConfig {
    /// `agent` with the perception mode and every other setting at `aprr eval`'s defaults
    /// (shipped checkpoints under `models/`, one thread, no pictures, no last mile), into `out`.
    pub fn defaults(agent: AgentKind, perception: PerceptionConfig, out: PathBuf) -> Self {
        Self {
            agent,
            rule: RuleConfig::default(),
            checkpoint: shipped_checkpoint(agent),
            rl_actions: ActionSelection::Auto,
            action_seed: 0,
            perception,
            sim: SimConfig::default(),
            threads: 1,
            out,
            viz: 0,
            progress: false,
            episode_source: String::new(),
            binary: String::new(),
            force_new: false,
            last_mile: LastMileKind::None,
            last_mile_config: LastMileConfig::default(),
            greedy: GreedyConfig::default(),
            last_mile_checkpoint: PathBuf::from(LAST_MILE),
            last_mile_actions: ActionSelection::Auto,
            polo_prior: PathBuf::from(POLO_PRIOR),
            lambda: LambdaMode::Learned,
            name: None,
            external: None,
            homes: None,
        }
    }
}

impl std::fmt::Debug for ExternalAgent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ExternalAgent({})", self.name)
    }
}

/// The method's display name (as in the paper's tables: `Rule*`, `Rule* + L-M`; ours
/// `Rule* + greedy L-M`).
pub(crate) fn agent_name(config: &EvalConfig) -> String {
    if let Some(name) = config
        .name
        .as_ref()
        .or(config.external.as_ref().map(|e| &e.name))
    {
        return name.clone();
    }
    let agent = match config.agent {
        AgentKind::Fbe => "FBE",
        AgentKind::Polo => "PoLo",
        AgentKind::Rule => "Rule*",
        AgentKind::Rl => "RL*",
        AgentKind::Aprr => match config.lambda {
            LambdaMode::Learned => "APRR",
            LambdaMode::Fixed(0.0) => "APRR (lambda = 0)",
            LambdaMode::Fixed(1.0) => "APRR (lambda = 1)",
            LambdaMode::Fixed(_) => "APRR (fixed lambda)",
            LambdaMode::VisitSwitch(_) => "APRR (visit-count switch)",
        },
    };
    match config.last_mile {
        LastMileKind::None => agent.to_string(),
        LastMileKind::Learned => format!("{agent} + L-M"),
        LastMileKind::GreedyConfidence => format!("{agent} + greedy L-M"),
    }
}

/// The Rule* / FBE config the agent runs with (APRR: its Rule Model's; `None` for RL*).
pub(crate) fn rule_config(config: &EvalConfig) -> Option<RuleConfig> {
    if config.external.is_some() {
        return None;
    }
    match config.agent {
        AgentKind::Rl => None,
        AgentKind::Rule | AgentKind::Aprr => Some(config.rule.clone()),
        AgentKind::Fbe => Some(RuleConfig {
            map: config.rule.map.clone(),
            planner: config.rule.planner.clone(),
            ..RuleConfig::fbe()
        }),
        AgentKind::Polo => Some(RuleConfig {
            map: config.rule.map.clone(),
            planner: config.rule.planner.clone(),
            polo: aprr_agent::PoloConfig {
                enabled: true,
                ..config.rule.polo.clone()
            },
            ..RuleConfig::polo()
        }),
    }
}

pub(crate) fn make_agent(config: &EvalConfig) -> EvalResult<Box<dyn Agent>> {
    let samples =
        config.external.is_none() && matches!(config.agent, AgentKind::Rl | AgentKind::Aprr);
    if config.action_seed != 0 && !samples {
        return Err(EvalError::Invalid(format!(
            "--action-seed {}: only RL* and APRR choose actions at random; this agent would \
             give the same episodes with any seed",
            config.action_seed
        )));
    }
    if let Some(external) = &config.external {
        return (external.make)();
    }
    if config.agent == AgentKind::Aprr {
        return make_aprr(config);
    }
    if let Some(rule) = rule_config(config) {
        if rule.polo.enabled {
            let prior = read_polo_prior(&config.polo_prior)?;
            return Ok(Box::new(RuleAgent::with_polo_prior(rule, prior)?));
        }
        return Ok(Box::new(RuleAgent::new(rule)?));
    }
    if !config.checkpoint.exists() {
        return Err(EvalError::Invalid(format!(
            "{}: no such RL checkpoint (the shipped RL* is {RL_STAR}, relative to the \
             repository root; or pass --checkpoint PATH, e.g. the model.safetensors that \
             `aprr train` writes)",
            config.checkpoint.display()
        )));
    }
    let mut agent = RlAgent::from_checkpoint(&config.checkpoint, config.rl_actions)
        .map_err(|e| EvalError::Invalid(e.to_string()))?;
    agent.set_action_seed(config.action_seed)?;
    Ok(Box::new(agent))
}

/// APRR's exploration agent: the checkpoint's policy (and Decision Net), Rule* as its Rule
/// Model, choosing from A_final as `--rl-actions` says (for `auto`, see
/// [`aprr_policy::aprr_selection`]).
fn make_aprr(config: &EvalConfig) -> EvalResult<Box<dyn Agent>> {
    if !config.checkpoint.exists() {
        return Err(EvalError::Invalid(format!(
            "{}: no such APRR checkpoint (stage 2 of `aprr train --config \
             configs/aprr_stage2.toml` writes one; a fixed lambda also runs on a policy \
             checkpoint such as {RL_STAR})",
            config.checkpoint.display()
        )));
    }
    let mut agent = AprrAgent::from_checkpoint(
        &config.checkpoint,
        config.rule.clone(),
        config.lambda,
        config.rl_actions,
    )
    .map_err(|e| EvalError::Invalid(e.to_string()))?;
    agent.set_action_seed(config.action_seed)?;
    Ok(Box::new(agent))
}

/// PoLo's prior file, read and checked.
fn read_polo_prior(path: &Path) -> EvalResult<Arc<aprr_agent::PoloPrior>> {
    if !path.exists() {
        return Err(EvalError::Invalid(format!(
            "{}: no such PoLo prior (the shipped one is {POLO_PRIOR}; `aprr polo-prior` \
             counts it on the train homes)",
            path.display()
        )));
    }
    Ok(Arc::new(aprr_agent::PoloPrior::from_json_file(path)?))
}

/// The last-mile agent of `config` (`None` without one).
pub(crate) fn make_last_mile(config: &EvalConfig) -> EvalResult<Option<Box<dyn LastMile>>> {
    match config.last_mile {
        LastMileKind::None => Ok(None),
        LastMileKind::GreedyConfidence => {
            Ok(Some(Box::new(GreedyLastMile::new(config.greedy.clone()))))
        }
        LastMileKind::Learned => {
            let path = &config.last_mile_checkpoint;
            if !path.exists() {
                return Err(EvalError::Invalid(format!(
                    "{}: no such last-mile checkpoint (the shipped one is {LAST_MILE}, \
                     relative to the repository root; or pass \
                     --last-mile-checkpoint PATH, a model.safetensors of `aprr train --config \
                     configs/last_mile.toml`)",
                    path.display()
                )));
            }
            let agent = RlAgent::last_mile_from_checkpoint(path, config.last_mile_actions)
                .map_err(|e| EvalError::Invalid(format!("{}: {e}", path.display())))?;
            Ok(Some(Box::new(agent)))
        }
    }
}

/// Reads `episodes.jsonl`; a truncated last line (an interrupted write) is dropped, and an
/// episode recorded twice is an error naming the line.
pub fn read_results(path: &Path) -> EvalResult<Vec<EpisodeResult>> {
    Ok(read_results_file(path)?.0)
}

/// The results of `path` and whether a truncated last line was dropped.
pub(crate) fn read_results_file(path: &Path) -> EvalResult<(Vec<EpisodeResult>, bool)> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok((Vec::new(), false)),
        Err(e) => return Err(io_error(path)(e)),
    };
    let lines: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty()).collect();
    let mut out = Vec::new();
    let mut seen = BTreeSet::new();
    let mut truncated = false;
    for (i, l) in lines.iter().enumerate() {
        match serde_json::from_str::<EpisodeResult>(l) {
            Ok(r) if !seen.insert(r.episode) => {
                return Err(EvalError::Invalid(format!(
                    "{}:{}: episode {} is recorded twice (two evaluations wrote into one \
                     directory?); keep one line per episode or start over with --force-new",
                    path.display(),
                    i + 1,
                    r.episode
                )));
            }
            Ok(r) => out.push(r),
            Err(_) if i + 1 == lines.len() => truncated = true,
            Err(e) => {
                return Err(EvalError::Invalid(format!(
                    "{}:{}: not an episode result: {e}",
                    path.display(),
                    i + 1
                )));
            }
        }
    }
    Ok((out, truncated))
}

/// Rewrites the results file with exactly `results` (drops a truncated tail), atomically.
pub(crate) fn rewrite(path: &Path, results: &[EpisodeResult]) -> EvalResult<()> {
    let mut text = String::new();
    for r in results {
        text.push_str(&serde_json::to_string(r).expect("results serialise"));
        text.push('\n');
    }
    atomic_write(path, text.as_bytes()).map_err(run_dir_error)
}

fn run_dir_error(e: aprr_run_dir::RunDirError) -> EvalError {
    EvalError::Invalid(e.to_string())
}

/// Locks `out`, checks (or, with `force_new`, starts) its manifest and returns the lock.
pub(crate) fn open_run_dir(config: &EvalConfig, manifest: &RunManifest) -> EvalResult<RunLock> {
    let out = &config.out;
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let lock = RunLock::acquire(out).map_err(run_dir_error)?;
    let path = out.join("run.json");
    if config.force_new {
        if let Some(aside) = move_aside(out, &RUN_FILES).map_err(run_dir_error)? {
            eprintln!(
                "notice: moved the previous run's files to {}",
                aside.display()
            );
        }
    } else if path.exists() {
        let text = std::fs::read_to_string(&path).map_err(io_error(&path))?;
        let there: RunManifest = serde_json::from_str(&text).map_err(|e| {
            EvalError::Invalid(format!("{}: not a run manifest: {e}", path.display()))
        })?;
        let differences = there.differences(manifest);
        if !differences.is_empty() {
            return Err(EvalError::Invalid(format!(
                "{} holds another run: {} differ (there vs now); choose another --out, or pass \
                 --force-new to move its files aside and start over",
                out.display(),
                differences.join(", ")
            )));
        }
        if there.binary != manifest.binary {
            eprintln!(
                "notice: resuming a run written by {} with {}",
                there.binary, manifest.binary
            );
        }
    } else if out.join("episodes.jsonl").exists() {
        return Err(EvalError::Invalid(format!(
            "{} holds results without a run manifest (run.json): its agent and configs are \
             unknown, so it is not resumed; choose another --out, or pass --force-new to move \
             its files aside",
            out.display()
        )));
    }
    let text = serde_json::to_string_pretty(manifest).expect("manifest serialises");
    atomic_write(&path, text.as_bytes()).map_err(run_dir_error)?;
    Ok(lock)
}

/// Evaluates `config` on `episodes` (validated: at least one) and returns the summary.
pub fn evaluate(config: &EvalConfig, split: &str, episodes: &[Episode]) -> EvalResult<Summary> {
    let mut summaries = evaluate_shared(std::slice::from_ref(config), split, episodes)?;
    Ok(summaries.pop().expect("one summary per config"))
}

pub(crate) fn write_summary(out: &Path, summary: &Summary) -> EvalResult<()> {
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(summary).expect("summary serialises");
    atomic_write(&path, text.as_bytes()).map_err(run_dir_error)?;
    let run = summary.run.as_ref().map_or(String::new(), |m| {
        format!(
            "\nRun: episodes from {}, max steps {}, sim config {}, agent config {}, detector \
             config {}{}{}; {}.\n",
            m.episode_source,
            m.max_steps,
            &m.sim_config_sha256[..12],
            &m.agent_config_sha256[..12],
            &m.detector_config_sha256[..12],
            m.checkpoint
                .as_ref()
                .map_or(String::new(), |(p, h)| format!(
                    ", checkpoint {p} ({})",
                    &h[..12]
                )),
            m.rl_actions
                .as_ref()
                .map_or(String::new(), |a| format!(", actions {a}")),
            m.binary
        )
    });
    let report = format!(
        "# {} with {} perception on {} ({} episodes)\n\n{}\nEnd reasons: {}\n{run}",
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
    atomic_write(&path, report.as_bytes()).map_err(run_dir_error)
}

//! `aprr eval`: an agent with a perception mode on a split, with the paper's metrics.

use crate::cmd_episodes::{load_config, split_episodes};
use anyhow::{Context, Result};
use aprr_agent::{AgentKind, GreedyConfig, HandOver, LastMileConfig, LastMileKind, RuleConfig};
use aprr_eval::{EvalConfig, PerceptionConfig, evaluate, markdown_table};
use aprr_perception::PerceptionMode;
use aprr_sim::HomeLibrary;
use aprr_sim_perception::SimDetectorConfig;
use aprr_types::Split;
use clap::Parser;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;

/// Arguments of `aprr eval`.
#[derive(Parser)]
pub struct Args {
    /// Agent.
    #[arg(long, value_enum)]
    agent: AgentKind,
    /// The RL agent's checkpoint (safetensors), for `--agent rl` (default: the shipped
    /// models/rl_star.safetensors, looked up from here, beside the binary and in its repository);
    /// for `--agent aprr` a stage-2 checkpoint (default models/aprr_explore.safetensors), or with
    /// a fixed `--lambda` any policy checkpoint.
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// How RL* picks actions: `auto` (`stop-head:0.5` for a network with a STOP head, else
    /// `sample`), `sample` (habitat-baselines), `greedy`, `stop-when-likely` (STOP
    /// only when most probable, moves sampled), `stop-above:P` (STOP when its probability is
    /// at least P, moves sampled), `greedy-stop-above:P` (the same, the most probable move),
    /// `stop-head:P` (STOP when the network's STOP head gives a success probability of at
    /// least P, moves sampled), `greedy-stop-head:P` (the same, the most probable move) or
    /// `never-stop` (moves only).
    #[arg(long, default_value = "auto")]
    rl_actions: String,
    /// Replicates of a sampling agent (RL*, APRR): the seed mixed into each episode's action
    /// stream (0, the default, is the stream of the episode's goal, as always). Several runs
    /// with different seeds on the same episodes go to `aprr compare BASE RUN RUN2 ...`, which
    /// averages them per episode. Refused for an agent that draws nothing at random.
    #[arg(long, default_value_t = 0)]
    action_seed: u64,
    /// Perception.
    #[arg(long, value_enum, default_value = "gt")]
    perception: PerceptionMode,
    /// Split: `val` (the fixed 400 episodes) or `train` (sampled from seed 0).
    #[arg(long, value_enum, default_value = "val")]
    split: Split,
    /// Evaluate the first N episodes only.
    #[arg(long)]
    episodes: Option<usize>,
    /// Episodes from an episode file (`aprr episodes --save` format) instead of --split.
    #[arg(long)]
    episodes_file: Option<PathBuf>,
    /// Step limit per episode (default: the sim config's `episode.max_steps`, 800).
    #[arg(long)]
    max_steps: Option<u32>,
    /// Worker threads (at most the machine's cores).
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Start over in --out: move the files of the run there into `previous-N/` (nothing is
    /// deleted) instead of resuming it.
    #[arg(long)]
    force_new: bool,
    /// Output directory (episodes.jsonl, summary.json, report.md, viz/).
    #[arg(long)]
    out: PathBuf,
    /// Draw pictures of the first K episodes.
    #[arg(long, default_value_t = 0)]
    viz: usize,
    /// Simulator config (TOML).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Rule* / FBE config (TOML, e.g. configs/rule.toml); FBE switches off the panorama, the
    /// receptacle visits and the blacklist.
    #[arg(long)]
    agent_config: Option<PathBuf>,
    /// Simulated-detector config (TOML), for `--perception sim-detector`.
    #[arg(long)]
    detector_config: Option<PathBuf>,
    /// Confidence threshold of the simulated detector (overrides its config).
    #[arg(long)]
    threshold: Option<f32>,
    /// ONNX model, for `--perception onnx` (needs the `onnx` feature).
    #[arg(long)]
    onnx_model: Option<PathBuf>,
    /// Class names of the ONNX model, one per line.
    #[arg(long)]
    onnx_classes: Option<PathBuf>,
    /// Input side of the ONNX model (pixels).
    #[arg(long, default_value_t = 640)]
    onnx_size: usize,
    /// The last mile after the exploration agent's STOP: none (the episode ends there),
    /// greedy-confidence (ours, non-learned) or learned (the paper's policy).
    #[arg(long, value_enum, default_value_t = LastMileKind::None)]
    last_mile: LastMileKind,
    /// Turn angle in the last mile, degrees (alpha: 15, the paper's best; 30 in its ablation).
    #[arg(long)]
    last_mile_turn_deg: Option<f32>,
    /// When the exploration agent hands over to the last mile: at its STOP, or as soon as it
    /// has confirmed the target within --last-mile-confirm-m (before its own final approach).
    #[arg(long, value_enum)]
    last_mile_hand_over: Option<HandOver>,
    /// With `--last-mile-hand-over confirmed`: the distance (m) to the confirmed target at which
    /// the last mile takes over (2.0).
    #[arg(long)]
    last_mile_confirm_m: Option<f32>,
    /// The learned last mile's checkpoint, for `--last-mile learned` (default: the shipped
    /// models/last_mile.safetensors).
    #[arg(long)]
    last_mile_checkpoint: Option<PathBuf>,
    /// How the learned last mile picks actions (the values of --rl-actions; here `auto` is
    /// `greedy-stop-head:0.5` for a network with a STOP head, as the shipped one, else `greedy`).
    #[arg(long, default_value = "auto")]
    last_mile_actions: String,
    /// PoLo's object-location prior, for `--agent polo` (default: the shipped
    /// models/polo_prior.json, counted on the train homes by `aprr polo-prior`).
    #[arg(long)]
    polo_prior: Option<PathBuf>,
    /// APRR's lambda: `learned` (the Decision Net), `fixed:X` with X in [0, 1] (ablations:
    /// `fixed:0` is Rule* as the Rule Model, `fixed:1` the learned policy alone) or `visits:K`
    /// (the paper's public code's hard switch: the policy while the agent's cell was visited more
    /// than K times). With `--rl-actions auto` APRR samples from A_final (as it trains) unless
    /// lambda is `fixed:0` or `visits:K` (then the argmax); `greedy` or `sample` choose.
    #[arg(long, default_value = "learned")]
    lambda: String,
    /// The method's name in summaries and tables (default: from --agent and --last-mile, e.g.
    /// `Rule* + L-M`); e.g. `UniTeam` for `--agent-config configs/uniteam.toml`.
    #[arg(long)]
    name: Option<String>,
}

/// An evaluation ready to run: its config, split and episodes.
pub struct Prepared {
    /// What to evaluate and where to write it.
    pub config: EvalConfig,
    /// The episodes' split.
    pub split: Split,
    /// The episodes, in order.
    pub episodes: Vec<aprr_sim::Episode>,
}

/// Train episodes are sampled up front; more than this is refused rather than left to hang.
const MAX_TRAIN_EPISODES: usize = 100_000;

/// What a caller preparing several evaluations finds once for all of them: the homes of one
/// simulator config and the val split's episodes in them (drawing the 400 takes about a second of
/// CPU: a geodesic field per candidate episode).
pub struct SharedInputs {
    /// The homes.
    pub homes: Arc<HomeLibrary>,
    /// The val split, all 400 episodes, in order.
    pub val_episodes: Vec<aprr_sim::Episode>,
}

impl SharedInputs {
    /// Draws the val split in `homes` (its homes in parallel, each generated on first use).
    pub fn new(homes: Arc<HomeLibrary>) -> Result<Self> {
        let val_episodes = split_episodes(&homes, Split::Val, 0, 0)?;
        Ok(Self {
            homes,
            val_episodes,
        })
    }
}

pub fn run(a: Args) -> Result<()> {
    let out = a.out.clone();
    let p = prepare(a, None)?;
    let summary = evaluate(&p.config, p.split.name(), &p.episodes)?;
    print!("{}", markdown_table(std::slice::from_ref(&summary)));
    println!(
        "wrote {}/episodes.jsonl, summary.json, report.md ({:.0} s)",
        out.display(),
        summary.wall_s
    );
    Ok(())
}

/// Checks the arguments, reads the configs and the episodes, and creates the output directory.
/// The homes (and the val split's episodes) come from `shared` when it was built from the run's
/// simulator config (a caller preparing several runs passes one), else from a new library; either
/// way the evaluation reuses them.
pub fn prepare(a: Args, shared: Option<&SharedInputs>) -> Result<Prepared> {
    let (agent, mode) = (a.agent, a.perception);
    anyhow::ensure!(a.episodes != Some(0), "--episodes must be at least 1");
    anyhow::ensure!(a.max_steps != Some(0), "--max-steps must be at least 1");
    let threads = crate::threads::capped(a.threads)?;
    let mut sim = load_config(&a.config)?;
    if let Some(m) = a.max_steps {
        sim.episode.max_steps = m;
    }
    let mut detector = match &a.detector_config {
        Some(p) => SimDetectorConfig::from_toml_file(p)?,
        None => SimDetectorConfig::default(),
    };
    if let Some(t) = a.threshold {
        detector.threshold = t;
        detector.validate()?;
    }
    std::fs::create_dir_all(&a.out)
        .with_context(|| format!("cannot create the output directory {}", a.out.display()))?;
    let probe = a.out.join(".write-test");
    std::fs::write(&probe, b"")
        .with_context(|| format!("the output directory {} is not writable", a.out.display()))?;
    std::fs::remove_file(&probe).ok();
    let shared = shared.filter(|s| s.homes.config() == &sim);
    let library = match shared {
        Some(s) => s.homes.clone(),
        None => Arc::new(HomeLibrary::new(sim.clone())),
    };
    let (split, mut episodes, episode_source) = match &a.episodes_file {
        Some(path) => episodes_from_file(path, &library)?,
        None => {
            let n = a.episodes.unwrap_or(400);
            anyhow::ensure!(
                a.split == Split::Val || n <= MAX_TRAIN_EPISODES,
                "--episodes {n} on the train split: at most {MAX_TRAIN_EPISODES} (train episodes \
                 are sampled before the run starts)"
            );
            let source = match a.split {
                Split::Val => "the val split".to_string(),
                Split::Train => "the train split, seed 0".to_string(),
            };
            let episodes = match (a.split, shared) {
                (Split::Val, Some(s)) => s.val_episodes.clone(),
                _ => split_episodes(&library, a.split, n as u64, 0)?,
            };
            (a.split, episodes, source)
        }
    };
    if let Some(n) = a.episodes {
        episodes.truncate(n);
    }
    let onnx_model = match (a.onnx_model, a.onnx_classes) {
        (Some(m), Some(c)) => Some((m, c, a.onnx_size)),
        _ => None,
    };
    let mut last_mile_config = LastMileConfig::default();
    if let Some(t) = a.last_mile_turn_deg {
        last_mile_config.turn_deg = t;
    }
    if let Some(h) = a.last_mile_hand_over {
        last_mile_config.hand_over = h;
    }
    if let Some(d) = a.last_mile_confirm_m {
        last_mile_config.confirm_distance_m = d;
    }
    last_mile_config.validate()?;
    let config = EvalConfig {
        last_mile: a.last_mile,
        last_mile_config,
        greedy: GreedyConfig::default(),
        last_mile_actions: a.last_mile_actions.parse().map_err(anyhow::Error::msg)?,
        last_mile_checkpoint: match (&a.last_mile_checkpoint, a.last_mile) {
            (Some(p), _) => p.clone(),
            (None, LastMileKind::Learned) => {
                crate::shipped::shipped_file("models/last_mile.safetensors")?
            }
            (None, _) => PathBuf::from("models/last_mile.safetensors"),
        },
        agent,
        rule: match &a.agent_config {
            Some(p) => RuleConfig::from_toml_file(p)?,
            None => RuleConfig::default(),
        },
        checkpoint: match (&a.checkpoint, agent) {
            (Some(p), _) => p.clone(),
            (None, AgentKind::Rl) => crate::shipped::shipped_file("models/rl_star.safetensors")?,
            (None, AgentKind::Aprr) => {
                crate::shipped::shipped_file("models/aprr_explore.safetensors")?
            }
            (None, _) => PathBuf::from("models/rl_star.safetensors"),
        },
        lambda: a.lambda.parse().map_err(anyhow::Error::msg)?,
        rl_actions: a.rl_actions.parse().map_err(anyhow::Error::msg)?,
        action_seed: a.action_seed,
        perception: PerceptionConfig {
            mode,
            sim_detector: detector,
            onnx_model,
        },
        sim,
        threads,
        out: a.out.clone(),
        viz: a.viz,
        progress: std::io::stderr().is_terminal(),
        episode_source,
        binary: crate::binary_id(),
        force_new: a.force_new,
        polo_prior: match (&a.polo_prior, agent) {
            (Some(p), _) => p.clone(),
            (None, AgentKind::Polo) => crate::shipped::shipped_file("models/polo_prior.json")?,
            (None, _) => PathBuf::from("models/polo_prior.json"),
        },
        name: a.name,
        external: None,
        homes: Some(library),
    };
    Ok(Prepared {
        config,
        split,
        episodes,
    })
}

/// The episodes of an episode file (checked against the homes), their split and a description
/// with the file's hash.
fn episodes_from_file(
    path: &std::path::Path,
    library: &HomeLibrary,
) -> Result<(Split, Vec<aprr_sim::Episode>, String)> {
    let episodes = aprr_sim::load_episodes_checked(path, library)?;
    let first = episodes
        .first()
        .with_context(|| format!("{}: holds no episodes", path.display()))?;
    let split = first.split;
    anyhow::ensure!(
        episodes.iter().all(|e| e.split == split),
        "{}: mixes splits; an evaluation runs on one split",
        path.display()
    );
    let hash = aprr_run_dir::sha256_file(path)?;
    Ok((
        split,
        episodes,
        format!("{} (sha256 {hash})", path.display()),
    ))
}

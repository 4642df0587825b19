//! `aprr eval`: an agent with a perception mode on a split, with the paper's metrics.

use crate::cmd_episodes::{load_config, split_episodes};
use anyhow::{Context, Result};
use aprr_agent::{AgentKind, RuleConfig};
use aprr_eval::{EvalConfig, PerceptionConfig, evaluate, markdown_table};
use aprr_perception::PerceptionMode;
use aprr_sim::HomeLibrary;
use aprr_sim_perception::SimDetectorConfig;
use aprr_types::Split;
use clap::Parser;
use std::io::IsTerminal;
use std::path::PathBuf;

/// Arguments of `aprr eval`.
#[derive(Parser)]
pub struct Args {
    /// Agent.
    #[arg(long, value_enum)]
    agent: AgentKind,
    /// The RL agent's checkpoint (safetensors), for `--agent rl`.
    #[arg(long, default_value = "models/rl_star.safetensors")]
    checkpoint: PathBuf,
    /// How RL* picks actions: `auto` (`stop-head:0.5` for a network with a STOP head, else
    /// `sample`), `sample` (habitat-baselines), `greedy`, `stop-when-likely` (STOP
    /// only when most probable, moves sampled), `stop-above:P` (STOP when its probability is
    /// at least P, moves sampled), `greedy-stop-above:P` (the same, the most probable move),
    /// `stop-head:P` (STOP when the network's STOP head gives a success probability of at
    /// least P, moves sampled) or `never-stop` (moves only).
    #[arg(long, default_value = "auto")]
    rl_actions: String,
    /// Perception.
    #[arg(long, value_enum, default_value = "gt")]
    perception: PerceptionMode,
    /// Split: `val` (the fixed 400 episodes) or `train` (sampled from seed 0).
    #[arg(long, value_enum, default_value = "val")]
    split: Split,
    /// Evaluate the first N episodes only.
    #[arg(long)]
    episodes: Option<usize>,
    /// Step limit per episode (800, paper).
    #[arg(long, default_value_t = 800)]
    max_steps: u32,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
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
}

pub fn run(a: Args) -> Result<()> {
    let (agent, mode, split) = (a.agent, a.perception, a.split);
    anyhow::ensure!(a.episodes != Some(0), "--episodes must be at least 1");
    anyhow::ensure!(a.max_steps >= 1, "--max-steps must be at least 1");
    let mut sim = load_config(&a.config)?;
    sim.episode.max_steps = a.max_steps;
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
    let library = HomeLibrary::new(sim.clone());
    let mut episodes = split_episodes(&library, split, a.episodes.unwrap_or(400) as u64, 0)?;
    if let Some(n) = a.episodes {
        episodes.truncate(n);
    }
    let onnx_model = match (a.onnx_model, a.onnx_classes) {
        (Some(m), Some(c)) => Some((m, c, a.onnx_size)),
        _ => None,
    };
    let config = EvalConfig {
        agent,
        rule: match &a.agent_config {
            Some(p) => RuleConfig::from_toml_file(p)?,
            None => RuleConfig::default(),
        },
        checkpoint: a.checkpoint.clone(),
        rl_actions: a.rl_actions.parse().map_err(anyhow::Error::msg)?,
        perception: PerceptionConfig {
            mode,
            sim_detector: detector,
            onnx_model,
        },
        sim,
        threads: a.threads,
        out: a.out.clone(),
        viz: a.viz,
        progress: std::io::stderr().is_terminal(),
    };
    let summary = evaluate(&config, split.name(), &episodes)?;
    print!("{}", markdown_table(std::slice::from_ref(&summary)));
    println!(
        "wrote {}/episodes.jsonl, summary.json, report.md ({:.0} s)",
        a.out.display(),
        summary.wall_s
    );
    Ok(())
}

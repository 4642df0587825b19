//! `aprr fit-decision`: the Decision Net fitted to `aprr compare-drivers`' branch points (ours,
//! issue 18: stage 2 on a counterfactual signal, `aprr_train::fit_branches`): held-out scores
//! by episode folds first, then the fit on all points, saved with the checkpoint's Category Net
//! as an APRR checkpoint whose driver is held for the comparison's stretch.

use anyhow::Result;
use aprr_eval::read_branch_points;
use aprr_policy::burn::prelude::Device;
use aprr_policy::{
    APRR_FORMAT, AprrMeta, AprrNet, CheckpointMeta, DecisionConfig, checkpoint_format,
    load_aprr_checkpoint, load_checkpoint, save_aprr_checkpoint,
};
use aprr_train::{BranchFitConfig, BranchSample, HeldOut, cross_validate, fit_branches};
use clap::Parser;
use std::path::{Path, PathBuf};

/// Arguments of `aprr fit-decision`.
#[derive(Parser)]
pub struct Args {
    /// The output directory of `aprr compare-drivers` (its branch_points.jsonl), on train
    /// episodes.
    #[arg(long)]
    branches: PathBuf,
    /// The checkpoint the comparison ran (its Category Net is kept; default: the shipped
    /// models/aprr_explore.safetensors).
    #[arg(long)]
    checkpoint: Option<PathBuf>,
    /// The comparison's stretch (`--hold` of compare-drivers): the fitted agent holds its
    /// driver that long.
    #[arg(long)]
    hold: u32,
    /// Passes over the points.
    #[arg(long, default_value_t = BranchFitConfig::default().epochs)]
    epochs: usize,
    /// Adam's learning rate.
    #[arg(long, default_value_t = BranchFitConfig::default().lr)]
    lr: f64,
    /// Weight of a point whose stretch changed nothing (label: the rules), against 1.
    #[arg(long, default_value_t = BranchFitConfig::default().tie_weight)]
    tie_weight: f32,
    /// Folds by episode for the held-out scores.
    #[arg(long, default_value_t = BranchFitConfig::default().folds)]
    folds: usize,
    /// Seed of the weights and the shuffles.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory (model.safetensors, fit.json).
    #[arg(long)]
    out: PathBuf,
}

pub fn run(a: Args) -> Result<()> {
    anyhow::ensure!(
        (1..=800).contains(&a.hold),
        "--hold {} is out of range, expected 1..=800",
        a.hold
    );
    anyhow::ensure!(
        a.folds != 1,
        "--folds 1 leaves nothing to train on: 0 or >= 2"
    );
    anyhow::ensure!(a.epochs >= 1, "--epochs must be at least 1");
    anyhow::ensure!(
        a.lr > 0.0 && a.lr <= 1.0,
        "--lr {} is out of range, expected (0, 1]",
        a.lr
    );
    anyhow::ensure!(
        (0.0..=1.0).contains(&a.tie_weight),
        "--tie-weight {} is out of range, expected [0, 1]",
        a.tie_weight
    );
    let checkpoint = match &a.checkpoint {
        Some(p) => p.clone(),
        None => crate::shipped::shipped_file("models/aprr_explore.safetensors")?,
    };
    let (explorer, policy, mut decision) = load_explorer(&checkpoint)?;
    decision.hold_steps = a.hold;
    let samples = read_samples(&a.branches.join("branch_points.jsonl"))?;
    let width = decision.input_len(policy.net.hidden);
    if let Some(s) = samples.iter().find(|s| s.input.len() != width) {
        anyhow::bail!(
            "{}: a branch point of episode {} has {} Decision Net inputs, this checkpoint's \
             Decision Net takes {width} (run compare-drivers on the same checkpoint)",
            a.branches.display(),
            s.episode,
            s.input.len()
        );
    }
    let fit = BranchFitConfig {
        epochs: a.epochs,
        lr: a.lr,
        tie_weight: a.tie_weight,
        folds: a.folds,
        seed: a.seed,
        ..BranchFitConfig::default()
    };
    let folds = cross_validate(&samples, &decision, policy.net.hidden, &fit);
    print!("{}", folds_table(&folds));
    let all: Vec<&BranchSample> = samples.iter().collect();
    let net = fit_branches(&all, &decision, policy.net.hidden, &fit);
    std::fs::create_dir_all(&a.out)?;
    let meta = AprrMeta {
        policy: CheckpointMeta {
            note: format!(
                "APRR's Decision Net fitted to the branch points of {} ({})",
                a.branches.display(),
                policy.note
            ),
            ..policy
        },
        decision,
    };
    let model = a.out.join("model.safetensors");
    save_aprr_checkpoint(
        &model,
        &AprrNet {
            explorer,
            decision: net,
        },
        &meta,
    )?;
    let report = serde_json::json!({
        "branches": a.branches.display().to_string(),
        "checkpoint": checkpoint.display().to_string(),
        "points": samples.len(),
        "hold": a.hold,
        "epochs": a.epochs, "lr": a.lr, "tie_weight": a.tie_weight, "folds": a.folds,
        "seed": a.seed,
        "held_out": folds,
    });
    std::fs::write(
        a.out.join("fit.json"),
        serde_json::to_string_pretty(&report)?,
    )?;
    println!("wrote {} and fit.json", model.display());
    Ok(())
}

/// The Category Net, its metadata and the Decision Net's config (the default for a plain
/// policy checkpoint).
fn load_explorer(
    path: &Path,
) -> Result<(aprr_policy::ActorCritic, CheckpointMeta, DecisionConfig)> {
    let device = Device::flex();
    if checkpoint_format(path)? == APRR_FORMAT {
        let (net, meta) = load_aprr_checkpoint(path, &device)?;
        return Ok((net.explorer, meta.policy, meta.decision));
    }
    let (explorer, meta) = load_checkpoint(path, &device)?;
    Ok((explorer, meta, DecisionConfig::default()))
}

/// The branch points of a compare-drivers file, as the fit sees them.
fn read_samples(path: &Path) -> Result<Vec<BranchSample>> {
    anyhow::ensure!(
        path.exists(),
        "{}: no such file (run aprr compare-drivers)",
        path.display()
    );
    let samples: Vec<BranchSample> = read_branch_points(path)?
        .into_iter()
        .map(|p| BranchSample {
            episode: p.episode,
            turned: p.turned(),
            input: p.input,
        })
        .collect();
    anyhow::ensure!(!samples.is_empty(), "{}: no branch points", path.display());
    Ok(samples)
}

/// A markdown table of the folds' held-out scores and their total.
fn folds_table(folds: &[HeldOut]) -> String {
    let mut t = String::from(
        "| fold | points | turned | log-loss (fit) | log-loss (constant) | gain per point (fit) | \
         gain (constant lambda) | lambda >= 0.5: points | their net per point |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let row = |name: &str, h: &HeldOut| {
        format!(
            "| {name} | {} | {} | {:.4} | {:.4} | {:+.4} | {:+.4} | {} | {:+.4} |\n",
            h.points,
            h.turned,
            h.log_loss,
            h.log_loss_constant,
            h.gain,
            h.gain_constant,
            h.above_half,
            h.gain_above_half
        )
    };
    for (k, h) in folds.iter().enumerate() {
        t += &row(&k.to_string(), h);
    }
    let total = pooled(folds);
    t += &row("all", &total);
    t
}

/// The folds' scores as one held-out set (weighted by their points and turned points).
fn pooled(folds: &[HeldOut]) -> HeldOut {
    let n: usize = folds.iter().map(|h| h.points).sum();
    let k: usize = folds.iter().map(|h| h.turned).sum();
    let by = |f: fn(&HeldOut) -> f64, w: fn(&HeldOut) -> usize, d: usize| {
        folds.iter().map(|h| f(h) * w(h) as f64).sum::<f64>() / d.max(1) as f64
    };
    HeldOut {
        points: n,
        turned: k,
        log_loss: by(|h| h.log_loss, |h| h.turned, k),
        log_loss_constant: by(|h| h.log_loss_constant, |h| h.turned, k),
        gain: by(|h| h.gain, |h| h.points, n),
        gain_constant: by(|h| h.gain_constant, |h| h.points, n),
        gain_above_half: by(|h| h.gain_above_half, |h| h.points, n),
        above_half: folds.iter().map(|h| h.above_half).sum(),
    }
}

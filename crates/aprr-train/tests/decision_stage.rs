//! APRR's stage 2: the Decision Net trains on a frozen stage-1 policy; a run stopped after its
//! first update and resumed matches an uninterrupted one update for update; the run's
//! `model.safetensors` is an `aprr-explore` file holding both networks; a stage-1 checkpoint
//! whose network is not the config's is refused naming the field.

use aprr_policy::{
    ActorCritic, CheckpointMeta, NetConfig, burn::prelude::Device, load_aprr_checkpoint,
    load_checkpoint, save_checkpoint,
};
use aprr_train::{
    DecisionTrainer, ObjectNavEnvs, OptimizerConfig, RunOptions, TaskKind, TrainConfig,
    run_decision_training,
};
use std::path::{Path, PathBuf};

fn net() -> NetConfig {
    NetConfig {
        image_features: 16,
        pose_features: 8,
        goal_embedding: 2,
        action_embedding: 4,
        hidden: 16,
        ..NetConfig::default()
    }
}

/// Folder `name` inside a scratch folder that is removed when the returned guard drops.
fn dir(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join(name);
    std::fs::create_dir_all(&d).unwrap();
    (root, d)
}

/// A stage-1 policy of `net` saved in `dir`, and a stage-2 config on it.
fn config(dir: &Path, net: NetConfig) -> TrainConfig {
    let path = dir.join("stage1.safetensors");
    let meta = CheckpointMeta {
        net: net.clone(),
        env_steps: 0,
        updates: 0,
        note: "test".into(),
    };
    save_checkpoint(&path, &ActorCritic::seeded(&net, &Device::flex(), 5), &meta).unwrap();
    let mut c = TrainConfig {
        num_envs: 2,
        rollout_steps: 16,
        total_env_steps: 64,
        checkpoint_every: 1,
        init_weights: path.display().to_string(),
        optimizer: OptimizerConfig {
            minibatches: 2,
            lr: 1e-2,
            ..OptimizerConfig::default()
        },
        net,
        ..TrainConfig::default()
    };
    c.task.kind = TaskKind::AprrStage2;
    c.task.max_steps = 40;
    c.aprr.critic_warmup_updates = 1;
    c
}

fn options(out: &Path, resume: bool) -> RunOptions {
    RunOptions {
        out: out.to_path_buf(),
        resume,
        progress: false,
        name: "test".into(),
    }
}

/// A stage-2 run of `c` into `out` (resumed from its checkpoint when `resume`).
fn run(c: &TrainConfig, out: &Path, resume: bool) -> Vec<aprr_train::UpdateMetrics> {
    run_decision_training(
        c.clone(),
        ObjectNavEnvs::new(c).unwrap(),
        &options(out, resume),
    )
    .unwrap()
}

/// The learning statistics of each update (timings aside).
fn learned(m: &[aprr_train::UpdateMetrics]) -> Vec<[f32; 8]> {
    m.iter()
        .map(|m| {
            [
                m.policy_loss,
                m.value_loss,
                m.entropy,
                m.lambda_mean,
                m.lambda_std,
                m.mean_return,
                m.lambda_grad,
                m.lambda_grad_z_visits,
            ]
        })
        .collect()
}

#[test]
fn stage_two_resumes_exactly_and_writes_both_networks() {
    let (_d_scratch, d) = dir("resume");
    let c = config(&d, net());
    let whole = d.join("whole");
    let snapshots = TrainConfig {
        snapshot_every: 1,
        ..c.clone()
    };
    let all = run_decision_training(
        snapshots,
        ObjectNavEnvs::new(&c).unwrap(),
        &options(&whole, false),
    )
    .unwrap();
    assert_eq!(all.len(), 2);
    assert_eq!(all[0].phase, "decision-critic");
    assert_eq!(all[1].phase, "decision");
    assert!(
        all.iter()
            .all(|m| m.lambda_mean > 0.0 && m.lambda_mean < 1.0)
    );
    // A_rl and A_rule disagree somewhere, so lambda's gradient is measured there.
    assert!(all.iter().all(|m| m.lambda_active > 0.0
        && m.lambda_active <= 1.0
        && m.lambda_grad.is_finite()
        && m.lambda_grad_z.is_finite()));
    // ... and along the state-dependent directions (F and D vary along the walks).
    assert!(all.iter().all(|m| {
        let z = [
            m.lambda_grad_z_visits,
            m.lambda_grad_z_density,
            m.lambda_grad_z_progress,
        ];
        z.iter().all(|v| v.is_finite()) && z.iter().any(|&v| v != 0.0)
    }));
    // The gradient's signal to noise over every direction of the Decision Net.
    assert!(
        all.iter()
            .all(|m| m.decision_grad_snr.is_finite() && m.decision_grad_snr > 0.0)
    );

    let parts = d.join("parts");
    let first = TrainConfig {
        total_env_steps: 32,
        ..c.clone()
    };
    run_decision_training(
        first.clone(),
        ObjectNavEnvs::new(&first).unwrap(),
        &options(&parts, false),
    )
    .unwrap();
    // Snapshots may change on resume: this session keeps one at update 2.
    let resumed = run_decision_training(
        TrainConfig {
            snapshot_every: 2,
            ..c.clone()
        },
        ObjectNavEnvs::new(&c).unwrap(),
        &options(&parts, true),
    )
    .unwrap();
    assert_eq!(learned(&resumed), learned(&all));
    // A snapshot per update, the last the run's model; the resumed run kept update 2's alone.
    let read = |p: PathBuf| std::fs::read(p).unwrap();
    let snaps = whole.join("snapshots");
    assert!(snaps.join("model_32.safetensors").is_file());
    assert_eq!(
        read(snaps.join("model_64.safetensors")),
        read(whole.join("model.safetensors"))
    );
    let kept: Vec<_> = std::fs::read_dir(parts.join("snapshots"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert_eq!(kept, ["model_64.safetensors"]);

    // The run's model holds the untouched stage-1 policy and the trained Decision Net.
    let (aprr, meta) =
        load_aprr_checkpoint(&whole.join("model.safetensors"), &Device::flex()).unwrap();
    assert_eq!(meta.policy.net, net());
    assert_eq!(meta.policy.env_steps, 64);
    let (stage1, _) = load_checkpoint(Path::new(&c.init_weights), &Device::flex()).unwrap();
    let probe = |m: &ActorCritic| {
        let obs = aprr_policy::ObsBatch::zeros(&net(), 1);
        let p = aprr_policy::Policy::new(m, net());
        let mut s = p.initial_state(1);
        p.step(&obs, &mut s, &[0.0]).unwrap().probs
    };
    assert_eq!(
        probe(&aprr.explorer),
        probe(&stage1),
        "stage 2 leaves the policy frozen"
    );
    // A plain policy loader refuses the two-network file, naming its format.
    let e = load_checkpoint(&whole.join("model.safetensors"), &Device::flex()).unwrap_err();
    assert!(e.to_string().contains("aprr-explore"), "{e}");
}

#[test]
fn a_stage_one_checkpoint_of_another_shape_is_refused() {
    let (_d_scratch, d) = dir("shape");
    let mut c = config(&d, net());
    c.net.hidden = 32; // the config's network is not the checkpoint's
    let e = DecisionTrainer::new(c.clone(), ObjectNavEnvs::new(&c).unwrap())
        .err()
        .expect("refused");
    let text = e.to_string();
    assert!(
        text.contains("init_weights") && text.contains("net_config differs"),
        "{text}"
    );
}

/// With `aprr.finetune_explorer` the Category Net (the actor head) learns through the mixture:
/// the run's policy gives other action probabilities than stage 1's but the same values (the
/// encoder, the LSTM and the critic stay frozen), and a run stopped after its second update
/// (the first that moves the head) and resumed matches an uninterrupted one.
#[test]
fn fine_tuning_moves_the_category_net_alone_and_resumes_exactly() {
    let (_d_scratch, d) = dir("finetune");
    let mut c = config(&d, net());
    c.aprr.finetune_explorer = true;
    c.aprr.explorer_lr = 1e-2;
    c.total_env_steps = 96;
    let whole = d.join("whole");
    let all = run(&c, &whole, false);
    assert_eq!(all.len(), 3);
    let parts = d.join("parts");
    let first = TrainConfig {
        total_env_steps: 64,
        ..c.clone()
    };
    run(&first, &parts, false);
    assert_eq!(learned(&run(&c, &parts, true)), learned(&all));

    let probe = |m: &ActorCritic| {
        let obs = aprr_policy::ObsBatch::zeros(&net(), 1);
        let p = aprr_policy::Policy::new(m, net());
        let mut s = p.initial_state(1);
        let out = p.step(&obs, &mut s, &[0.0]).unwrap();
        (out.probs, out.values)
    };
    let (aprr, _) =
        load_aprr_checkpoint(&whole.join("model.safetensors"), &Device::flex()).unwrap();
    let (stage1, _) = load_checkpoint(Path::new(&c.init_weights), &Device::flex()).unwrap();
    let ((tuned_p, tuned_v), (frozen_p, frozen_v)) = (probe(&aprr.explorer), probe(&stage1));
    assert_ne!(tuned_p, frozen_p, "the Category Net moved");
    assert_eq!(tuned_v, frozen_v, "the critic and the trunk did not");
}

/// With a held driver (`decision.hold_steps` = 3) stage 2 learns on the draws alone (about a
/// third of the samples are active), writes the option into the model's metadata, resumes
/// exactly from a checkpoint taken in the middle of a stretch (16 steps per update), and refuses
/// the option with a fine-tuned Category Net, naming the field.
#[test]
fn a_held_driver_learns_on_its_draws_and_resumes_exactly() {
    let (_d_scratch, d) = dir("hold");
    let mut c = config(&d, net());
    c.decision.hold_steps = 3;
    c.decision.lambda_bias = 0.0; // lambda about 0.5: both drivers drawn often
    c.seed = 5; // the Category Net drives both environments at the checkpoint
    c.total_env_steps = 96;
    let whole = d.join("whole");
    let all = run(&c, &whole, false);
    assert_eq!(all.len(), 3);
    assert!(
        all.iter().all(|m| (0.25..=0.5).contains(&m.lambda_active)
            && m.lambda_grad.is_finite()
            && m.decision_grad_snr > 0.0),
        "{:?}",
        all.iter().map(|m| m.lambda_active).collect::<Vec<_>>()
    );
    assert!(all[1].policy_loss != 0.0 || all[2].policy_loss != 0.0);
    let parts = d.join("parts");
    let first = TrainConfig {
        total_env_steps: 32,
        ..c.clone()
    };
    run(&first, &parts, false);
    assert_eq!(learned(&run(&c, &parts, true)), learned(&all));
    let (_, meta) =
        load_aprr_checkpoint(&whole.join("model.safetensors"), &Device::flex()).unwrap();
    assert_eq!(meta.decision.hold_steps, 3);

    c.aprr.finetune_explorer = true;
    let e = DecisionTrainer::new(c.clone(), ObjectNavEnvs::new(&c).unwrap())
        .err()
        .expect("refused");
    assert!(e.to_string().contains("decision.hold_steps"), "{e}");
}

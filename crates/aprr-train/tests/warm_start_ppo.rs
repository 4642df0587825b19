//! The recipe for PPO on a warm-started policy (APRR's stage 1 from the cloned RL*), proven on
//! the corridor: a critic warm-up that leaves the actor as it was, then PPO that improves on
//! the clone; and PPO through the STOP head's gate (`ppo.stop_by_head`), where the head decides
//! the STOPs and the actor learns the moves.

use aprr_policy::{NetConfig, ObsBatch, Policy};
use aprr_train::{
    CorridorEnvs, ImitationConfig, PpoConfig, StopHeadTrainingConfig, TrainConfig, Trainer,
    UpdateMetrics, save_train_checkpoint,
};
use std::path::{Path, PathBuf};

mod common;
use common::{config, envs, run, serial};

fn net() -> NetConfig {
    config().net
}

/// Folder `name` inside a scratch folder that is removed when the returned guard drops.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join(name);
    std::fs::create_dir_all(&dir).unwrap();
    (root, dir)
}

/// Clones the corridor's expert for `updates` updates (the whole run) and saves the weights.
fn cloned(dir: &Path, updates: u64, net: NetConfig) -> PathBuf {
    let steps = 8 * 32 * updates;
    let c = TrainConfig {
        imitation: ImitationConfig {
            env_steps: steps,
            ..ImitationConfig::default()
        },
        total_env_steps: steps,
        net,
        ..config()
    };
    let mut t = Trainer::new(c, envs()).unwrap();
    run(&mut t, updates);
    save_train_checkpoint(&t, dir).unwrap();
    dir.join("model.safetensors")
}

/// The action probabilities and values on a fixed probe batch.
fn probe(t: &Trainer<CorridorEnvs>) -> (Vec<f32>, Vec<f32>) {
    let net = t.config().net.clone();
    let policy = Policy::new(t.model(), net.clone());
    let mut obs = ObsBatch::zeros(&net, 2);
    obs.image
        .iter_mut()
        .enumerate()
        .for_each(|(i, v)| *v = (i % 5) as f32 / 5.0);
    let mut s = policy.initial_state(2);
    let out = policy.step(&obs, &mut s, &[0.0, 0.0]).unwrap();
    (out.probs, out.values)
}

fn mean_success(ms: &[UpdateMetrics]) -> f32 {
    ms.iter().map(|m| m.success_rate).sum::<f32>() / ms.len() as f32
}

#[test]
fn critic_warmup_leaves_the_actor_then_ppo_improves_the_warm_start() {
    let _serial = serial();
    let (_scratch, dir) = scratch("critic");
    let weights = cloned(&dir, 6, net());
    let c = TrainConfig {
        init_weights: weights.display().to_string(),
        ppo: PpoConfig {
            critic_warmup_updates: 5,
            target_kl: 0.02,
            ..config().ppo
        },
        ..config()
    };
    let mut t = Trainer::new(c, envs()).unwrap();
    let (probs0, values0) = probe(&t);
    let warm = run(&mut t, 5);
    let (probs1, values1) = probe(&t);
    let later = run(&mut t, 60);
    let (probs2, _) = probe(&t);
    assert!(warm.iter().all(|m| m.phase == "critic-warmup"));
    assert!(later.iter().all(|m| m.phase == "ppo"));
    // The warm-up trains the critic alone: the same actor, other values.
    assert_eq!(probs0, probs1, "the actor moved in the critic's warm-up");
    assert_ne!(values0, values1, "the critic did not move");
    assert_ne!(probs1, probs2, "PPO did not move the actor");
    // PPO improves on the clone (about 0.5 in the warm-up's rollouts), and never falls below it.
    let start = mean_success(&warm);
    let end = mean_success(&later[40..]);
    let low = later.iter().map(|m| m.success_rate).fold(1.0, f32::min);
    let s: Vec<f32> = later.iter().map(|m| m.success_rate).collect();
    assert!(
        (0.3..0.7).contains(&start),
        "the clone is half-trained: {start}"
    );
    assert!(end > start + 0.2, "PPO from {start} to {end}: {s:?}");
    assert!(
        low > start - 0.05,
        "PPO fell below the clone ({start}): {s:?}"
    );
}

/// The cloned policy of [`cloned`] with a STOP head trained on the corridor's success check.
fn cloned_with_head(dir: &Path) -> PathBuf {
    let weights = cloned(dir, 6, net());
    let head_dir = dir.join("head");
    let steps = 8 * 32 * 20;
    let c = TrainConfig {
        init_weights: weights.display().to_string(),
        stop_head: StopHeadTrainingConfig {
            env_steps: steps,
            ..StopHeadTrainingConfig::default()
        },
        total_env_steps: steps,
        net: NetConfig {
            stop_head: 8,
            ..net()
        },
        ..config()
    };
    let mut t = Trainer::new(c, envs()).unwrap();
    run(&mut t, 20);
    save_train_checkpoint(&t, &head_dir).unwrap();
    head_dir.join("model.safetensors")
}

#[test]
fn ppo_through_the_stop_heads_gate_lets_the_head_stop_and_the_actor_move() {
    let _serial = serial();
    let (_scratch, dir) = scratch("gate");
    let weights = cloned_with_head(&dir);
    let gated = |stop_by_head: bool| TrainConfig {
        init_weights: weights.display().to_string(),
        net: NetConfig {
            stop_head: 8,
            ..net()
        },
        ppo: PpoConfig {
            critic_warmup_updates: 3,
            target_kl: 0.02,
            stop_by_head,
            ..config().ppo
        },
        ..config()
    };
    let mut actor = Trainer::new(gated(false), envs()).unwrap();
    let mut t = Trainer::new(gated(true), envs()).unwrap();
    let a = run(&mut actor, 3);
    let ms = run(&mut t, 40);
    let s: Vec<f32> = ms.iter().map(|m| m.success_rate).collect();
    assert!(ms[..3].iter().all(|m| m.phase == "critic-warmup"), "{s:?}");
    // The same weights: sampled from the actor alone the clone succeeds about half the time;
    // through the gate the trained head makes the STOPs, and it knows where they succeed.
    let (alone, through_gate) = (mean_success(&a), mean_success(&ms[..3]));
    assert!(alone < 0.7, "{alone}");
    assert!(through_gate > 0.95, "{through_gate}");
    // PPO on the gated distribution keeps it there (the head's inputs drift with the trunk it
    // reads; PPO does not train the head).
    let low = s.iter().copied().fold(1.0, f32::min);
    assert!(low > 0.85, "{s:?}");
}

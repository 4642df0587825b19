//! The last mile's recipe on a small task before the long run: random starts near the target
//! (no Rule* STOPs to gather), ground-truth perception, 2 environments. Cloning the teacher
//! (DAgger, the policy driving more and more) gives a policy that finishes last miles on its own
//! far more often than PPO alone in as many steps (measured: 0.50 against 0.22 over the last 8
//! updates), and the PPO updates that follow keep it there. BC here takes 4 epochs at lr 1e-3:
//! with 2 at 3e-4 (the long run's) 12 k steps teach too little to show.

use aprr_perception::PerceptionMode;
use aprr_policy::NetConfig;
use aprr_train::{
    ImitationConfig, LastMileEnvs, LastMileTaskConfig, OptimizerConfig, PpoConfig, TaskConfig,
    TaskKind, TrainConfig, Trainer, UpdateMetrics,
};

fn config(imitation_steps: u64, total: u64) -> TrainConfig {
    TrainConfig {
        seed: 3,
        num_envs: 2,
        rollout_steps: 128,
        total_env_steps: total,
        optimizer: OptimizerConfig {
            minibatches: 1,
            epochs: 4,
            lr: 1e-3,
            ..Default::default()
        },
        ppo: PpoConfig {
            target_kl: 0.02,
            ..Default::default()
        },
        imitation: ImitationConfig {
            env_steps: imitation_steps,
            expert_share_end: 0.0,
            value_coef: 0.5,
            ..Default::default()
        },
        net: NetConfig {
            image_features: 64,
            hidden: 64,
            egomotion: true,
            detection_inputs: true,
            ..NetConfig::default()
        },
        task: TaskConfig {
            kind: TaskKind::LastMile,
            perception: PerceptionMode::Gt,
            ..TaskConfig::default()
        },
        last_mile: LastMileTaskConfig {
            stop_episodes: 0,
            stop_start_share: 0.0,
            budget_steps: 40,
            random_max_m: 1.5,
            ..LastMileTaskConfig::default()
        },
        ..TrainConfig::default()
    }
}

/// Every update's metrics of a run of `config`.
fn train(config: TrainConfig) -> Vec<UpdateMetrics> {
    let envs = LastMileEnvs::new(&config).unwrap();
    let mut trainer = Trainer::new(config, envs).unwrap();
    let mut all = Vec::new();
    while !trainer.finished() {
        all.push(trainer.update().unwrap());
    }
    all
}

/// The mean of the updates' success rates (each over the last 100 episodes).
fn successes(m: &[UpdateMetrics]) -> f32 {
    m.iter().map(|u| u.success_rate).sum::<f32>() / m.len() as f32
}

#[test]
fn cloning_the_teacher_then_ppo_finishes_last_miles() {
    // The two runs are independent: one thread each, so the test takes one run's time.
    let (cloned, fresh) = std::thread::scope(|s| {
        let cloned = s.spawn(|| train(config(12_288, 16_384)));
        let fresh = s.spawn(|| train(config(0, 16_384)));
        (cloned.join().unwrap(), fresh.join().unwrap())
    });
    let ppo: Vec<_> = cloned
        .iter()
        .filter(|m| m.phase == "ppo")
        .cloned()
        .collect();
    assert_eq!(ppo.len(), 16, "4,096 PPO steps");
    let (after, before) = (successes(&ppo[8..]), successes(&fresh[fresh.len() - 8..]));
    eprintln!("success over the last 8 updates: PPO alone {before:.3}, cloned then PPO {after:.3}");
    assert!(
        after > 0.3,
        "the cloned policy finishes {after:.3} of its last miles"
    );
    assert!(
        after > before + 0.1,
        "cloned {after:.3} vs PPO alone {before:.3}"
    );
}

//! The corridor tests' shared set-up (`corridor_learning.rs`, `warm_start_ppo.rs`): the run
//! config, the environments, a loop of updates, and the lock that runs them one at a time.

use aprr_policy::NetConfig;
use aprr_train::{CorridorEnvs, OptimizerConfig, PpoConfig, TrainConfig, Trainer, UpdateMetrics};

/// The tests of a file run one at a time: burn's CPU kernels share rayon's pool, and a
/// sibling test's load there changes how float reductions are split, hence the last bits of the
/// results the resume test compares.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

pub fn serial() -> std::sync::MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

pub fn config() -> TrainConfig {
    TrainConfig {
        seed: 7,
        num_envs: 8,
        rollout_steps: 32,
        total_env_steps: 8 * 32 * 150,
        optimizer: OptimizerConfig {
            lr: 2e-3,
            epochs: 4,
            minibatches: 2,
            max_grad_norm: 0.5,
            ..OptimizerConfig::default()
        },
        ppo: PpoConfig {
            entropy_coef: 0.01,
            ..PpoConfig::default()
        },
        net: NetConfig {
            image_height: 17,
            image_width: 17,
            conv_channels: [4, 8, 8],
            image_features: 16,
            pose_features: 8,
            goal_embedding: 2,
            action_embedding: 4,
            hidden: 16,
            ..NetConfig::default()
        },
        ..TrainConfig::default()
    }
}

pub fn envs() -> CorridorEnvs {
    CorridorEnvs::new(8, 5, 20)
}

pub fn run(trainer: &mut Trainer<CorridorEnvs>, updates: u64) -> Vec<UpdateMetrics> {
    (0..updates).map(|_| trainer.update().unwrap()).collect()
}

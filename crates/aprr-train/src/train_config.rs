//! The training configuration (`configs/rl_star.toml`): PPO's hyperparameters with SPEC section
//! 7's defaults, the network's sizes and the task.

use crate::error::{TrainError, TrainResult};
use aprr_policy::NetConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Seed of everything random in the run: weights, action sampling, minibatch order and the
    /// training episode stream.
    pub seed: u64,
    /// Environments stepped in parallel (N).
    pub num_envs: usize,
    /// Steps per environment per rollout (128).
    pub rollout_steps: usize,
    /// Budget: environment steps to train for.
    pub total_env_steps: u64,
    /// Adam learning rate (3e-4).
    pub lr: f64,
    /// Adam epsilon (1e-5).
    pub adam_eps: f32,
    /// PPO clip range of the ratio and of the value (0.2).
    pub clip: f32,
    /// Epochs over each rollout (2).
    pub epochs: usize,
    /// Minibatches per epoch, split by environment so sequences stay whole (2).
    pub minibatches: usize,
    /// Value loss coefficient (0.5).
    pub value_coef: f32,
    /// Entropy coefficient (0.001).
    pub entropy_coef: f32,
    /// Global gradient norm clip (0.2).
    pub max_grad_norm: f32,
    /// Discount (0.99).
    pub gamma: f32,
    /// GAE lambda (0.95).
    pub gae_lambda: f32,
    /// Clip the value loss around the rollout's values (habitat-baselines: true).
    pub clip_value_loss: bool,
    /// Normalise advantages per minibatch (CleanRL: true).
    pub normalize_advantages: bool,
    /// Write a checkpoint every this many updates.
    pub checkpoint_every: u64,
    /// Behaviour cloning from Rule* before PPO (ours, not the paper's RL*): environment steps
    /// whose expert actions the policy learns by cross-entropy (the critic starts learning with
    /// PPO); 0 trains with PPO from scratch.
    pub bc_env_steps: u64,
    /// The share of executed actions that are the expert's at the end of behaviour cloning: it
    /// falls linearly from 1 at the start to this value, the policy's own samples making up the
    /// rest while the expert still labels every step (DAgger, Ross et al. 2011). 1 = plain
    /// behaviour cloning, the expert drives throughout.
    pub bc_expert_share_end: f32,
    /// Behaviour cloning: weight of the steps whose image shows the target object (the approach
    /// and the STOP decision, a small share of the steps) relative to the others (1 = plain
    /// cross-entropy).
    pub bc_visible_weight: f32,
    /// Behaviour cloning: extra weight of the expert's STOP labels (one per episode), multiplied
    /// with the visibility weight (1 = none).
    pub bc_stop_weight: f32,
    /// Behaviour cloning: coefficient of the critic's value loss on the executed actions'
    /// returns, so the critic is warm when PPO starts (0 = the critic starts with PPO).
    pub bc_value_coef: f32,
    /// Behaviour cloning: the label (and, when the expert drives, the action) is STOP wherever
    /// stopping would succeed (the simulator's privileged check: within 0.1 m of a viewpoint,
    /// target in view), besides the expert's own STOPs, so STOP is taught by one visual criterion
    /// instead of the expert's map-based rule (ours).
    pub bc_stop_on_success: bool,
    /// Weights (a `model.safetensors` or checkpoint written by `aprr train`, same `[net]`) to
    /// start from instead of the seed's initialisation; `""` = none. Counters, optimizer and
    /// schedules start fresh.
    pub init_weights: String,
    /// STOP-head training (ours; needs `net.stop_head` > 0, `init_weights` and no behaviour
    /// cloning): the first this many environment steps train only the STOP head, by binary
    /// cross-entropy on the simulator's success check at every step, the rest of the network
    /// frozen and the policy driving with its own moves (it never STOPs, so the episodes run to
    /// the step limit and visit the target's surroundings at length); 0 = none.
    pub stop_head_env_steps: u64,
    /// STOP-head training: weight of the steps where a STOP would succeed relative to the others
    /// (1 = the head learns the success probability itself).
    pub stop_head_positive_weight: f32,
    /// The network.
    pub net: NetConfig,
    /// The task.
    pub task: TaskConfig,
}

/// The ObjectNav training task (RL*: habitat's nav-to-object reward).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// Perception during training: `gt` or `sim-detector`.
    pub perception: String,
    /// Step limit of a training episode (800, as evaluation).
    pub max_steps: u32,
    /// Reward per step (-0.005).
    pub slack_reward: f32,
    /// Reward of a successful STOP (+10).
    pub success_reward: f32,
    /// Weight of the decrease of the geodesic distance to the nearest viewpoint (1.0 per m).
    pub distance_weight: f32,
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            perception: "gt".into(),
            max_steps: 800,
            slack_reward: -0.005,
            success_reward: 10.0,
            distance_weight: 1.0,
        }
    }
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            seed: 0,
            num_envs: 8,
            rollout_steps: 128,
            total_env_steps: 2_000_000,
            lr: 3e-4,
            adam_eps: 1e-5,
            clip: 0.2,
            epochs: 2,
            minibatches: 2,
            value_coef: 0.5,
            entropy_coef: 0.001,
            max_grad_norm: 0.2,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_value_loss: true,
            normalize_advantages: true,
            checkpoint_every: 10,
            bc_env_steps: 0,
            bc_expert_share_end: 1.0,
            bc_visible_weight: 1.0,
            bc_stop_weight: 1.0,
            bc_value_coef: 0.0,
            bc_stop_on_success: false,
            init_weights: String::new(),
            stop_head_env_steps: 0,
            stop_head_positive_weight: 1.0,
            net: NetConfig::default(),
            task: TaskConfig::default(),
        }
    }
}

impl TrainConfig {
    /// Reads a TOML file (missing fields take defaults, unknown fields are errors) and checks it.
    pub fn from_toml_file(path: &Path) -> TrainResult<Self> {
        let err = |message: String| TrainError::Config {
            field: path.display().to_string(),
            message,
        };
        let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
        let c: Self = toml::from_str(&text).map_err(|e| err(e.to_string()))?;
        c.validate().map_err(|e| err(e.to_string()))?;
        Ok(c)
    }

    /// Checks every value, naming the first bad field and what was expected.
    pub fn validate(&self) -> TrainResult<()> {
        let bad = |field: &str, message: String| {
            Err(TrainError::Config {
                field: field.into(),
                message,
            })
        };
        if self.num_envs == 0 || self.rollout_steps == 0 || self.epochs == 0 {
            return bad(
                "num_envs / rollout_steps / epochs",
                "expected positive counts".into(),
            );
        }
        if self.minibatches == 0 || !self.num_envs.is_multiple_of(self.minibatches) {
            return bad(
                "minibatches",
                format!(
                    "{} does not divide num_envs = {} (minibatches are whole environments)",
                    self.minibatches, self.num_envs
                ),
            );
        }
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !positive(self.lr) || !positive(self.clip as f64) || !positive(self.max_grad_norm as f64)
        {
            return bad("lr / clip / max_grad_norm", "expected > 0".into());
        }
        if !(0.0..=1.0).contains(&self.gamma) || !(0.0..=1.0).contains(&self.gae_lambda) {
            return bad("gamma / gae_lambda", "expected values in [0, 1]".into());
        }
        if !(0.0..=1.0).contains(&self.bc_expert_share_end) {
            return bad(
                "bc_expert_share_end",
                format!("{}, expected a share in [0, 1]", self.bc_expert_share_end),
            );
        }
        let weights = [
            ("bc_visible_weight", self.bc_visible_weight),
            ("bc_stop_weight", self.bc_stop_weight),
        ];
        for (field, w) in weights {
            if !(w.is_finite() && w > 0.0) {
                return bad(field, format!("{w}, expected a weight > 0"));
            }
        }
        if !(self.bc_value_coef.is_finite() && self.bc_value_coef >= 0.0) {
            return bad(
                "bc_value_coef",
                format!("{}, expected >= 0", self.bc_value_coef),
            );
        }
        self.validate_stop_head()?;
        if self.checkpoint_every == 0 {
            return bad("checkpoint_every", "expected at least 1".into());
        }
        if !["gt", "sim-detector"].contains(&self.task.perception.as_str()) {
            return bad(
                "task.perception",
                format!(
                    "`{}`, expected `gt` or `sim-detector`",
                    self.task.perception
                ),
            );
        }
        self.net.validate().map_err(|m| TrainError::Config {
            field: "net".into(),
            message: m,
        })
    }

    /// Checks the STOP-head training fields against the rest.
    fn validate_stop_head(&self) -> TrainResult<()> {
        let w = self.stop_head_positive_weight;
        let message = if !(w.is_finite() && w > 0.0) {
            format!("stop_head_positive_weight is {w}, expected a weight > 0")
        } else if self.stop_head_env_steps == 0 {
            return Ok(());
        } else if self.net.stop_head == 0 {
            "stop_head_env_steps > 0 needs a STOP head: net.stop_head > 0".into()
        } else if self.init_weights.is_empty() {
            "stop_head_env_steps > 0 trains a head on a trained policy: set init_weights".into()
        } else if self.bc_env_steps > 0 {
            "stop_head_env_steps > 0 with bc_env_steps > 0: train the head after cloning, in a \
             run of its own (bc_env_steps = 0)"
                .into()
        } else {
            return Ok(());
        };
        Err(TrainError::Config {
            field: "stop_head_env_steps".into(),
            message,
        })
    }

    /// Environment steps per rollout (N * T).
    pub fn batch_steps(&self) -> u64 {
        (self.num_envs * self.rollout_steps) as u64
    }
}

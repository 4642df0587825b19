//! The training configuration (`configs/rl_star.toml`), in sections: the run itself at the top,
//! then `[optimizer]` (shared by every phase), `[ppo]`, `[imitation]` (behaviour cloning / DAgger
//! from Rule*), `[stop_head]`, `[net]` and `[task]`. Defaults are docs/TASK.md section 7's.
//! A file may name a `base` config and hold only what it changes (`aprr-config`).

use crate::error::{TrainError, TrainResult};
use crate::explore_reward::ExploreRewardConfig;
use crate::last_mile_task::LastMileTaskConfig;
use aprr_perception::PerceptionMode;
use aprr_policy::{DecisionConfig, NetConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// A training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Seed of everything random in the run: weights, action sampling, minibatch order and the
    /// training episode stream.
    pub seed: u64,
    /// Environments stepped in parallel (N; 8).
    pub num_envs: usize,
    /// Steps per environment per rollout (128, TASK.md section 7).
    pub rollout_steps: usize,
    /// Budget: environment steps to train for (2 M).
    pub total_env_steps: u64,
    /// Write a checkpoint every this many updates (10).
    pub checkpoint_every: u64,
    /// Also keep the network of every this many updates as `snapshots/model_<env
    /// steps>.safetensors` (0: none; a multiple of `checkpoint_every`), to pick a point of the
    /// run afterwards on train episodes.
    pub snapshot_every: u64,
    /// Weights (a `model.safetensors` or checkpoint written by `aprr train`, same `[net]`) to
    /// start from instead of the seed's initialisation; `""` = none. Counters, optimizer and
    /// schedules start fresh.
    pub init_weights: String,
    /// Adam and the gradient steps, shared by every phase.
    pub optimizer: OptimizerConfig,
    /// PPO's loss and advantages.
    pub ppo: PpoConfig,
    /// Behaviour cloning / DAgger from Rule* before PPO (ours).
    pub imitation: ImitationConfig,
    /// Training a separate STOP head on a frozen policy (ours).
    pub stop_head: StopHeadTrainingConfig,
    /// The network.
    pub net: NetConfig,
    /// The task.
    pub task: TaskConfig,
    /// The last-mile task (with `task.kind = "last-mile"`).
    pub last_mile: LastMileTaskConfig,
    /// APRR's exploration rewards (with `task.kind = "aprr-stage1"` or `"aprr-stage2"`).
    pub explore_reward: ExploreRewardConfig,
    /// APRR's Decision Net (stage 2).
    pub decision: DecisionConfig,
    /// APRR's stage 2 beyond the Decision Net's sizes.
    pub aprr: AprrStageConfig,
}

/// APRR's stage 2 (paper Eq. 6): the Decision Net trained by PPO on top of the stage-1 policy
/// named by `init_weights`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AprrStageConfig {
    /// Fine-tune the stage-1 policy's Category Net (its actor head) with the Decision Net
    /// (false: frozen, the default). The gradient of `log A_final` reaches the head through A_rl
    /// (Eq. 5) on the rollout's LSTM states: the encoder and the LSTM stay frozen.
    pub finetune_explorer: bool,
    /// The Category Net's learning rate when fine-tuned (0.0001; the Decision Net's is
    /// `optimizer.lr`).
    pub explorer_lr: f32,
    /// Updates at the start that train the Decision Net's critic alone, lambda frozen (the
    /// critic learns the warm-started mixture's values before its advantages steer lambda).
    pub critic_warmup_updates: u64,
    /// Weight of the pull of lambda towards its initial value, sigmoid(`decision.lambda_bias`):
    /// the per-sample KL from Bernoulli(lambda0) to Bernoulli(lambda) added to PPO's loss
    /// (ours, `lambda_prior.rs`; 0 = off, PPO alone, the paper's and the shipped run's).
    pub lambda_prior_coef: f32,
}

/// Adam and the passes over each rollout, for every phase.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OptimizerConfig {
    /// Adam learning rate (3e-4, TASK.md section 7).
    pub lr: f64,
    /// Adam epsilon (1e-5, TASK.md section 7).
    pub adam_eps: f32,
    /// Global gradient norm clip (0.2, TASK.md section 7).
    pub max_grad_norm: f32,
    /// Epochs over each rollout (2, TASK.md section 7).
    pub epochs: usize,
    /// Minibatches per epoch, split by environment so sequences stay whole (2, TASK.md section 7).
    pub minibatches: usize,
}

/// PPO (TASK.md section 7, DD-PPO's reference values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PpoConfig {
    /// Clip range of the ratio and of the value (0.2).
    pub clip: f32,
    /// Value loss coefficient (0.5).
    pub value_coef: f32,
    /// Entropy coefficient (0.001).
    pub entropy_coef: f32,
    /// Discount (0.99); also discounts the returns the critic regresses on in imitation.
    pub gamma: f32,
    /// GAE lambda (0.95).
    pub gae_lambda: f32,
    /// Clip the value loss around the rollout's values (habitat-baselines: true).
    pub clip_value_loss: bool,
    /// Normalise advantages per minibatch (CleanRL: true).
    pub normalize_advantages: bool,
    /// Stop an update's epochs once an epoch ends with an approximate KL above this (CleanRL's
    /// `target_kl`; 0 = off, DD-PPO's setting) (0).
    pub target_kl: f32,
    /// PPO updates at the start of the phase that train the critic head alone on the detached
    /// LSTM states, the actor frozen (ours, for a warm-started policy: the critic learns the
    /// policy's values before its advantages steer the actor) (0).
    pub critic_warmup_updates: u64,
    /// Act and learn with the STOP head's gate (ours; needs `net.stop_head` > 0): the rollout
    /// samples from APRR's A_rl (`aprr_policy::gated_distribution`: STOP gets the head's
    /// probability q when q >= 0.5, else nothing; the actor's moves share the rest) and PPO's
    /// log-probabilities are that distribution's, so the actor learns the moves and the
    /// head, which PPO does not train, keeps deciding where to stop (false: the actor's softmax
    /// over all four actions, habitat-baselines').
    pub stop_by_head: bool,
}

/// Behaviour cloning / DAgger from Rule* (ours, not the paper's RL*).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImitationConfig {
    /// Environment steps whose expert actions the policy learns by cross-entropy before PPO;
    /// 0 trains with PPO from scratch (0).
    pub env_steps: u64,
    /// The share of executed actions that are the expert's at the end of imitation: it falls
    /// linearly from 1 at the start to this value, the policy's own samples making up the rest
    /// while the expert still labels every step (DAgger, Ross et al. 2011). 1 = plain behaviour
    /// cloning, the expert drives throughout (1).
    pub expert_share_end: f32,
    /// Weight of the steps whose image shows the target object (the approach and the STOP
    /// decision, a small share of the steps) relative to the others (1 = plain cross-entropy).
    pub visible_weight: f32,
    /// Extra weight of the STOP labels, multiplied with the visibility weight (1 = none).
    pub stop_weight: f32,
    /// Coefficient of the critic's value loss on the executed actions' returns, so the critic is
    /// warm when PPO starts (0 = the critic starts with PPO).
    pub value_coef: f32,
    /// The label (and, when the expert drives, the action) is STOP wherever stopping would
    /// succeed (the simulator's privileged check: within 0.1 m of a viewpoint, target in view),
    /// besides the expert's own STOPs, so STOP is taught by one visual criterion instead of the
    /// expert's map-based rule (false).
    pub stop_on_success: bool,
}

/// Training the STOP head alone (ours; needs `net.stop_head` > 0, `init_weights` and no imitation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StopHeadTrainingConfig {
    /// The first this many environment steps train only the STOP head, by binary cross-entropy
    /// on the simulator's success check at every step, the rest of the network frozen and the
    /// policy driving with its own moves (it never STOPs, so the episodes run to the step limit
    /// and visit the target's surroundings at length); 0 = none (0).
    pub env_steps: u64,
    /// Weight of the steps where a STOP would succeed relative to the others (1 = the head
    /// learns the success probability itself).
    pub positive_weight: f32,
}

/// The ObjectNav training task (RL*: habitat's nav-to-object reward) and the components'
/// config files.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TaskConfig {
    /// Which task: `objectnav` (exploration, RL*) or `last-mile` (the last-mile policy, from
    /// where an exploration STOP leaves the robot; `[last_mile]`) (`objectnav`).
    pub kind: TaskKind,
    /// Perception during training: `gt` or `sim-detector` (`gt`).
    pub perception: PerceptionMode,
    /// Step limit of a training episode (800, as evaluation).
    pub max_steps: u32,
    /// Reward per step (-0.005).
    pub slack_reward: f32,
    /// Reward of a successful STOP (+10).
    pub success_reward: f32,
    /// Reward of a STOP that fails (0: none, RL*; habitat's nav-to-object reward subtracts
    /// `bad_term_pen` here: the KuzHum-style row's -5).
    pub bad_stop_reward: f32,
    /// Weight of the decrease of the geodesic distance to the nearest viewpoint (1.0 per m).
    pub distance_weight: f32,
    /// Weight of the decrease of |yaw - theta_v| of the nearest viewpoint, per radian, on steps
    /// that start and end within `heading_within_m` of it (0: off; habitat's NavToObj reward
    /// turns towards the goal's heading near it: the KuzHum-style row's dense term).
    pub heading_weight: f32,
    /// Geodesic distance to the nearest viewpoint within which `heading_weight` counts (1.0 m).
    pub heading_within_m: f32,
    /// The simulator's config file (`configs/sim.toml` format); `""` = the defaults. Its
    /// `episode.max_steps` is replaced by `max_steps`.
    pub sim_config: String,
    /// The semantic map's and planner's config file (`configs/map.toml` format); `""` = the
    /// defaults.
    pub map_config: String,
    /// The expert's (Rule*'s) config file (`configs/rule.toml` format); `""` = the defaults.
    pub rule_config: String,
    /// The simulated detector's config file (`configs/sim_detector.toml` format), read with
    /// `perception = "sim-detector"`; `""` = the defaults.
    pub detector_config: String,
}

/// The training tasks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TaskKind {
    /// Whole ObjectNav episodes with habitat's nav-to-object reward.
    #[default]
    Objectnav,
    /// Last-mile episodes with the reward of paper Eq. 7-9.
    LastMile,
    /// APRR's exploration stage 1: whole episodes, PPO on the policy, reward Eq. 1-2.
    AprrStage1,
    /// APRR's stage 2: the Decision Net by PPO on the frozen stage-1 policy and Rule*,
    /// reward Eq. 6.
    AprrStage2,
}

impl Default for AprrStageConfig {
    fn default() -> Self {
        Self {
            finetune_explorer: false,
            explorer_lr: 1e-4,
            critic_warmup_updates: 5,
            lambda_prior_coef: 0.0,
        }
    }
}

impl TaskKind {
    /// APRR's stages (rewards Eq. 1-2 and 6 on the agent's own map).
    pub fn is_aprr(self) -> bool {
        matches!(self, TaskKind::AprrStage1 | TaskKind::AprrStage2)
    }
}

impl Default for OptimizerConfig {
    fn default() -> Self {
        Self {
            lr: 3e-4,
            adam_eps: 1e-5,
            max_grad_norm: 0.2,
            epochs: 2,
            minibatches: 2,
        }
    }
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            clip: 0.2,
            value_coef: 0.5,
            entropy_coef: 0.001,
            gamma: 0.99,
            gae_lambda: 0.95,
            clip_value_loss: true,
            normalize_advantages: true,
            target_kl: 0.0,
            critic_warmup_updates: 0,
            stop_by_head: false,
        }
    }
}

impl Default for ImitationConfig {
    fn default() -> Self {
        Self {
            env_steps: 0,
            expert_share_end: 1.0,
            visible_weight: 1.0,
            stop_weight: 1.0,
            value_coef: 0.0,
            stop_on_success: false,
        }
    }
}

impl Default for StopHeadTrainingConfig {
    fn default() -> Self {
        Self {
            env_steps: 0,
            positive_weight: 1.0,
        }
    }
}

impl Default for TaskConfig {
    fn default() -> Self {
        Self {
            kind: TaskKind::Objectnav,
            perception: PerceptionMode::Gt,
            max_steps: 800,
            slack_reward: -0.005,
            success_reward: 10.0,
            bad_stop_reward: 0.0,
            distance_weight: 1.0,
            heading_weight: 0.0,
            heading_within_m: 1.0,
            sim_config: String::new(),
            map_config: String::new(),
            rule_config: String::new(),
            detector_config: String::new(),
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
            checkpoint_every: 10,
            snapshot_every: 0,
            init_weights: String::new(),
            optimizer: OptimizerConfig::default(),
            ppo: PpoConfig::default(),
            imitation: ImitationConfig::default(),
            stop_head: StopHeadTrainingConfig::default(),
            net: NetConfig::default(),
            task: TaskConfig::default(),
            last_mile: LastMileTaskConfig::default(),
            explore_reward: ExploreRewardConfig::default(),
            decision: DecisionConfig::default(),
            aprr: AprrStageConfig::default(),
        }
    }
}

/// A range error as the crate's config error.
fn range(e: aprr_config::RangeError) -> TrainError {
    TrainError::Config {
        field: e.field,
        message: format!("is {}, expected {}", e.value, e.expected),
    }
}

impl TrainConfig {
    /// Reads a TOML file and the chain of `base` files it names (missing fields take defaults,
    /// unknown fields are errors) and checks it.
    pub fn from_toml_file(path: &Path) -> TrainResult<Self> {
        let err = |message: String| TrainError::Config {
            field: path.display().to_string(),
            message,
        };
        let c: Self = aprr_config::load_toml(path).map_err(|e| TrainError::Config {
            field: e.path().to_string(),
            message: e.message().to_string(),
        })?;
        c.validate().map_err(|e| match e {
            TrainError::Config { field, message } => TrainError::Config {
                field: format!("{}: {field}", path.display()),
                message,
            },
            other => err(other.to_string()),
        })?;
        Ok(c)
    }

    /// The resolved config as TOML (what a run writes to its `config.toml`).
    pub fn to_toml(&self) -> TrainResult<String> {
        toml::to_string(self).map_err(|e| TrainError::Config {
            field: "config".into(),
            message: e.to_string(),
        })
    }

    /// Checks every value, naming the first bad field, its value and the allowed range.
    pub fn validate(&self) -> TrainResult<()> {
        use aprr_config::{check_count, check_f32, check_positive};
        let o = &self.optimizer;
        check_count("num_envs", self.num_envs, 1, 1024).map_err(range)?;
        check_count("rollout_steps", self.rollout_steps, 1, 100_000).map_err(range)?;
        check_count("total_env_steps", self.total_env_steps, 1, u64::MAX).map_err(range)?;
        check_count("checkpoint_every", self.checkpoint_every, 1, u64::MAX).map_err(range)?;
        if !self.snapshot_every.is_multiple_of(self.checkpoint_every) {
            return Err(TrainError::Config {
                field: "snapshot_every".into(),
                message: format!(
                    "{} is not a multiple of checkpoint_every = {} (0: no snapshots)",
                    self.snapshot_every, self.checkpoint_every
                ),
            });
        }
        check_positive("optimizer.lr", o.lr, 1.0).map_err(range)?;
        check_positive("optimizer.adam_eps", o.adam_eps, 1.0).map_err(range)?;
        check_positive("optimizer.max_grad_norm", o.max_grad_norm, 1e6).map_err(range)?;
        check_count("optimizer.epochs", o.epochs, 1, 1000).map_err(range)?;
        if o.minibatches == 0 || !self.num_envs.is_multiple_of(o.minibatches) {
            return Err(TrainError::Config {
                field: "optimizer.minibatches".into(),
                message: format!(
                    "{} does not divide num_envs = {} (minibatches are whole environments)",
                    o.minibatches, self.num_envs
                ),
            });
        }
        let p = &self.ppo;
        check_positive("ppo.clip", p.clip, 10.0).map_err(range)?;
        check_f32("ppo.value_coef", p.value_coef, 0.0, 1000.0).map_err(range)?;
        check_f32("ppo.entropy_coef", p.entropy_coef, 0.0, 10.0).map_err(range)?;
        check_f32("ppo.gamma", p.gamma, 0.0, 1.0).map_err(range)?;
        check_f32("ppo.gae_lambda", p.gae_lambda, 0.0, 1.0).map_err(range)?;
        check_f32("ppo.target_kl", p.target_kl, 0.0, 10.0).map_err(range)?;
        if p.stop_by_head && self.net.stop_head == 0 {
            return Err(TrainError::Config {
                field: "ppo.stop_by_head".into(),
                message:
                    "is true, which needs a STOP head: net.stop_head > 0 (and init_weights with a \
                          trained head)"
                        .into(),
            });
        }
        self.validate_imitation()?;
        self.validate_stop_head()?;
        let t = &self.task;
        if t.perception == PerceptionMode::Onnx {
            return Err(TrainError::Config {
                field: "task.perception".into(),
                message: "`onnx`: training with the onnx detector is not supported, expected \
                          `gt` or `sim-detector`"
                    .into(),
            });
        }
        check_count("task.max_steps", t.max_steps, 1, 100_000).map_err(range)?;
        check_f32("task.slack_reward", t.slack_reward, -100.0, 100.0).map_err(range)?;
        check_f32("task.success_reward", t.success_reward, -1000.0, 1000.0).map_err(range)?;
        check_f32("task.bad_stop_reward", t.bad_stop_reward, -1000.0, 1000.0).map_err(range)?;
        check_f32("task.distance_weight", t.distance_weight, -100.0, 100.0).map_err(range)?;
        check_f32("task.heading_weight", t.heading_weight, -100.0, 100.0).map_err(range)?;
        check_f32("task.heading_within_m", t.heading_within_m, 0.0, 100.0).map_err(range)?;
        self.last_mile.validate().map_err(range)?;
        self.validate_aprr()?;
        self.net.validate().map_err(|m| TrainError::Config {
            field: "net".into(),
            message: m,
        })
    }

    /// Checks `[explore_reward]`, `[decision]` and `[aprr]` against the task.
    fn validate_aprr(&self) -> TrainResult<()> {
        let field = |m: String| {
            let (f, rest) = m.split_once(" = ").unwrap_or(("config", &m));
            TrainError::Config {
                field: f.to_string(),
                message: format!("= {rest}"),
            }
        };
        self.explore_reward.validate().map_err(field)?;
        self.decision.validate().map_err(field)?;
        if self.task.kind == TaskKind::AprrStage2 && self.init_weights.is_empty() {
            return Err(TrainError::Config {
                field: "init_weights".into(),
                message: "is empty: stage 2 trains the Decision Net on a stage-1 policy, name \
                          its checkpoint (e.g. models/rl_star.safetensors)"
                    .into(),
            });
        }
        aprr_config::check_f32("aprr.explorer_lr", self.aprr.explorer_lr, 0.0, 1.0)
            .map_err(range)?;
        let coef = self.aprr.lambda_prior_coef;
        aprr_config::check_f32("aprr.lambda_prior_coef", coef, 0.0, 100.0).map_err(range)?;
        if self.decision.hold_steps > 1 && self.aprr.finetune_explorer {
            return Err(TrainError::Config {
                field: "decision.hold_steps".into(),
                message: format!(
                    "= {} with aprr.finetune_explorer = true: a held driver is implemented for \
                     the Decision Net alone (set hold_steps = 1 or finetune_explorer = false)",
                    self.decision.hold_steps
                ),
            });
        }
        Ok(())
    }

    /// Checks the `[imitation]` fields.
    fn validate_imitation(&self) -> TrainResult<()> {
        use aprr_config::check_f32;
        let i = &self.imitation;
        check_f32("imitation.expert_share_end", i.expert_share_end, 0.0, 1.0).map_err(range)?;
        check_f32("imitation.visible_weight", i.visible_weight, 1e-6, 1e6).map_err(range)?;
        check_f32("imitation.stop_weight", i.stop_weight, 1e-6, 1e6).map_err(range)?;
        check_f32("imitation.value_coef", i.value_coef, 0.0, 1000.0).map_err(range)
    }

    /// Checks the `[stop_head]` fields against the rest.
    fn validate_stop_head(&self) -> TrainResult<()> {
        let s = &self.stop_head;
        aprr_config::check_f32("stop_head.positive_weight", s.positive_weight, 1e-6, 1e6)
            .map_err(range)?;
        let message = if s.env_steps == 0 {
            return Ok(());
        } else if self.net.stop_head == 0 {
            "stop_head.env_steps > 0 needs a STOP head: net.stop_head > 0".into()
        } else if self.init_weights.is_empty() {
            "stop_head.env_steps > 0 trains a head on a trained policy: set init_weights".into()
        } else if self.imitation.env_steps > 0 {
            "stop_head.env_steps > 0 with imitation.env_steps > 0: train the head after cloning, \
             in a run of its own (imitation.env_steps = 0)"
                .into()
        } else {
            return Ok(());
        };
        Err(TrainError::Config {
            field: "stop_head.env_steps".into(),
            message,
        })
    }

    /// Environment steps per rollout (N * T).
    pub fn batch_steps(&self) -> u64 {
        (self.num_envs * self.rollout_steps) as u64
    }
}

//! Neural policies on burn 0.22 (the pure-Rust `flex` CPU backend): the observation encoding
//! ([`ObsBatch`], plain vectors), the actor-critic network with its LSTM ([`ActorCritic`]),
//! safetensors checkpoints, batched inference behind a framework-free face ([`Policy`]), and
//! the RL agent that runs a trained network behind the [`aprr_agent::Agent`] trait, and an
//! optional separate STOP classifier ([`StopHead`]); APRR's exploration agent ([`AprrAgent`]: the
//! policy, the Rule Model and the [`DecisionNet`] mixing them by Eq. 5).

mod actor_critic;
mod aprr_agent;
mod aprr_checkpoint;
mod checkpoint;
mod decision_net;
mod error;
mod held_driver;
mod map_fields;
mod mixture;
mod net_config;
mod obs_batch;
mod policy;
mod rl_agent;
mod stop_head;
mod target_range;
mod visit_stats;

pub use actor_critic::{
    ActorCritic, ActorCriticOutput, LstmState, float_tensor, int_tensor, to_vec,
};
pub use aprr_agent::{AprrAgent, LambdaMode, MixtureTrace, aprr_selection};
pub use aprr_checkpoint::{
    APRR_FORMAT, APRR_VERSION, AprrMeta, AprrNet, load_aprr_checkpoint, save_aprr_checkpoint,
};
pub use checkpoint::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, CheckpointMeta, checkpoint_format, load_checkpoint,
    load_trunk_weights, read_meta, save_checkpoint,
};
pub use decision_net::{
    DecisionConfig, DecisionNet, DecisionOutput, append_decision_input, decision_input,
};
pub use error::{PolicyError, PolicyResult};
pub use held_driver::HeldDriver;
pub use map_fields::{FIELD_CHANNELS, FIELD_INPUTS, FIELD_SCALE_M, MapFields, encode_fields};
pub use mixture::{
    MIN_PROB, gated_distribution, gated_distribution_tensor, mix, mixture_log_probs,
    rule_distribution,
};
pub use net_config::{
    ACTIONS, DETECTION_INPUTS, EGOMOTION_INPUTS, IMAGE_CHANNELS, MAP_CHANNELS, NetConfig,
    POSE_INPUTS,
};
pub use obs_batch::{ObsBatch, ObsSlot, StepHistory, detection_inputs, encode};
pub use policy::{Policy, PolicyState, PolicyStep};
pub use rl_agent::{ActionSelection, RlAgent, action_stream, choose, sample_index};
pub use stop_head::{MASK_STATS, StopHead, mask_stats};
pub use target_range::{RANGE_INPUTS, range_inputs};
pub use visit_stats::{STATS_AT_AGENT, STATS_PER_WINDOW, visit_stats_into, visit_stats_len};

/// burn, re-exported for the trainer (autodiff, optimizers).
pub use burn;

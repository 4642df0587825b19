//! Neural policies on burn 0.22 (the pure-Rust `flex` CPU backend): the observation encoding
//! ([`ObsBatch`], plain vectors), the actor-critic network with its LSTM ([`ActorCritic`]),
//! safetensors checkpoints, batched inference behind a framework-free face ([`Policy`]), and
//! the RL agent that runs a trained network behind the [`aprr_agent::Agent`] trait, and an
//! optional separate STOP classifier ([`StopHead`]).

mod actor_critic;
mod checkpoint;
mod error;
mod map_fields;
mod net_config;
mod obs_batch;
mod policy;
mod rl_agent;
mod stop_head;

pub use actor_critic::{
    ActorCritic, ActorCriticOutput, LstmState, float_tensor, int_tensor, to_vec,
};
pub use checkpoint::{
    CHECKPOINT_FORMAT, CHECKPOINT_VERSION, CheckpointMeta, load_checkpoint, load_trunk_weights,
    read_meta, save_checkpoint,
};
pub use error::{PolicyError, PolicyResult};
pub use map_fields::{FIELD_CHANNELS, FIELD_INPUTS, FIELD_SCALE_M, encode_fields};
pub use net_config::{
    ACTIONS, DETECTION_INPUTS, EGOMOTION_INPUTS, IMAGE_CHANNELS, MAP_CHANNELS, NetConfig,
    POSE_INPUTS,
};
pub use obs_batch::{ObsBatch, ObsSlot, StepHistory, detection_inputs, encode};
pub use policy::{Policy, PolicyState, PolicyStep};
pub use rl_agent::{ActionSelection, RlAgent, choose, sample_index};
pub use stop_head::{MASK_STATS, StopHead, mask_stats};

/// burn, re-exported for the trainer (autodiff, optimizers).
pub use burn;

//! The framework-free face of a network: batched inference on plain vectors with an opaque
//! recurrent state. Rollouts and agents use this; only the trainer touches burn.

use crate::actor_critic::{ActorCritic, LstmState, float_tensor, to_vec};
use crate::checkpoint::{CheckpointMeta, load_checkpoint};
use crate::error::{PolicyError, PolicyResult};
use crate::net_config::{ACTIONS, NetConfig};
use crate::obs_batch::ObsBatch;
use burn::prelude::*;
use burn::tensor::activation::{sigmoid, softmax};
use std::path::Path;

/// The recurrent state of `n` sequences (opaque).
#[derive(Clone, Debug)]
pub struct PolicyState(pub(crate) LstmState);

impl PolicyState {
    /// Zero state of `n` sequences of width `hidden` on `device`.
    pub fn zeros(n: usize, hidden: usize, device: &Device) -> Self {
        Self(LstmState::zeros(n, hidden, device))
    }

    /// The hidden and cell states as `[n * hidden]` vectors (for rollout storage).
    pub fn to_vecs(&self) -> (Vec<f32>, Vec<f32>) {
        (to_vec(self.0.h.clone()), to_vec(self.0.c.clone()))
    }

    /// The state from `[n * hidden]` vectors.
    pub fn from_vecs(h: &[f32], c: &[f32], hidden: usize, device: &Device) -> Self {
        let n = h.len() / hidden;
        Self(LstmState {
            h: float_tensor(h, [n, hidden], device),
            c: float_tensor(c, [n, hidden], device),
        })
    }

    /// The burn state, for the trainer.
    pub fn into_inner(self) -> LstmState {
        self.0
    }
}

/// What one batched step gives.
#[derive(Clone, Debug, PartialEq)]
pub struct PolicyStep {
    /// Action probabilities `[n, 4]` row-major (order of [`aprr_types::Action::ALL`]).
    pub probs: Vec<f32>,
    /// State values `[n]`.
    pub values: Vec<f32>,
    /// The STOP head's probabilities that a STOP now succeeds `[n]` (empty without a head).
    pub stop: Vec<f32>,
}

/// A network for inference.
#[derive(Clone, Debug)]
pub struct Policy {
    model: ActorCritic,
    config: NetConfig,
    device: Device,
}

impl Policy {
    /// Wraps `model` (its non-autodiff copy, on the CPU).
    pub fn new(model: &ActorCritic, config: NetConfig) -> Self {
        let device = Device::flex();
        let model = model.valid().to_device(&device);
        Self {
            model,
            config,
            device,
        }
    }

    /// Loads a checkpoint for inference on the CPU.
    pub fn from_checkpoint(path: &Path) -> PolicyResult<(Self, CheckpointMeta)> {
        let device = Device::flex();
        let (model, meta) = load_checkpoint(path, &device)?;
        Ok((Self::new(&model, meta.net.clone()), meta))
    }

    /// The network's sizes.
    pub fn config(&self) -> &NetConfig {
        &self.config
    }

    /// The device inference runs on.
    pub fn device(&self) -> &Device {
        &self.device
    }

    /// Zero state for `n` sequences.
    pub fn initial_state(&self, n: usize) -> PolicyState {
        PolicyState(LstmState::zeros(n, self.config.hidden, &self.device))
    }

    /// One step of `obs.n` sequences; `keep[i] = 0` zeroes sequence `i`'s state first (an
    /// episode start). Updates `state`.
    pub fn step(
        &self,
        obs: &ObsBatch,
        state: &mut PolicyState,
        keep: &[f32],
    ) -> PolicyResult<PolicyStep> {
        self.check(obs, keep)?;
        let (out, next) = self
            .model
            .step(&self.config, obs, state.0.clone(), keep, &self.device);
        state.0 = next;
        Ok(PolicyStep {
            probs: to_vec(softmax(out.logits, 1)),
            values: to_vec(out.values),
            stop: out
                .stop_logits
                .map_or_else(Vec::new, |z| to_vec(sigmoid(z))),
        })
    }

    fn check(&self, obs: &ObsBatch, keep: &[f32]) -> PolicyResult<()> {
        let c = &self.config;
        let want = [
            ("image", obs.image.len(), obs.n * c.image_len()),
            ("map", obs.map.len(), obs.n * c.map_len()),
            ("pose", obs.pose.len(), obs.n * c.pose_len()),
            ("object", obs.object.len(), obs.n),
            ("receptacle", obs.receptacle.len(), obs.n),
            ("prev_action", obs.prev_action.len(), obs.n),
            ("keep", keep.len(), obs.n),
        ];
        for (name, got, expected) in want {
            if got != expected {
                return Err(PolicyError::Observation(format!(
                    "{name} has {got} values, expected {expected} for a batch of {}",
                    obs.n
                )));
            }
        }
        let bad_id = obs
            .prev_action
            .iter()
            .any(|&a| !(0..=ACTIONS as i64).contains(&a));
        if bad_id {
            return Err(PolicyError::Observation(
                "prev_action ids must be in 0..=4".into(),
            ));
        }
        Ok(())
    }
}

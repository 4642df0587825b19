//! APRR's exploration checkpoint (`models/aprr_explore.safetensors`): the stage-1 exploration
//! policy (an [`ActorCritic`]) and its Decision Net in one safetensors file, format
//! `aprr-explore`, whose metadata carries both configs, so the file loads on its own.

use crate::actor_critic::ActorCritic;
use crate::checkpoint::{
    CheckpointMeta, bad, check_finite_weights, meta_of_format, read_header, sort_metadata,
};
use crate::decision_net::{DecisionConfig, DecisionNet};
use crate::error::{PolicyError, PolicyResult};
use burn::prelude::*;
use burn::store::{ModuleSnapshot, SafetensorsStore};
use std::path::Path;

/// The format name of APRR exploration checkpoints.
pub const APRR_FORMAT: &str = "aprr-explore";
/// The version of that format this build reads and writes.
pub const APRR_VERSION: u32 = 1;

/// The exploration policy and its Decision Net.
#[derive(Module, Debug)]
pub struct AprrNet {
    /// The stage-1 policy: encoder, LSTM, Category Net (A_rl), critic.
    pub explorer: ActorCritic,
    /// The Decision Net (lambda) and its critic.
    pub decision: DecisionNet,
}

/// What an APRR checkpoint says about itself: the policy's metadata and the Decision Net's
/// config.
#[derive(Clone, Debug, PartialEq)]
pub struct AprrMeta {
    /// The exploration policy's config and the training progress.
    pub policy: CheckpointMeta,
    /// The Decision Net's config.
    pub decision: DecisionConfig,
}

/// Writes `net` and `meta` to `path`.
pub fn save_aprr_checkpoint(path: &Path, net: &AprrNet, meta: &AprrMeta) -> PolicyResult<()> {
    let cfg = |e: toml::ser::Error| PolicyError::Config(e.to_string());
    let m = &meta.policy;
    let mut store = SafetensorsStore::from_file(path)
        .overwrite(true)
        .metadata("aprr_format", APRR_FORMAT)
        .metadata("aprr_format_version", APRR_VERSION.to_string())
        .metadata("net_config", toml::to_string(&m.net).map_err(cfg)?)
        .metadata(
            "decision_config",
            toml::to_string(&meta.decision).map_err(cfg)?,
        )
        .metadata("env_steps", m.env_steps.to_string())
        .metadata("updates", m.updates.to_string())
        .metadata("note", m.note.clone());
    net.save_into(&mut store).map_err(|e| PolicyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    sort_metadata(path)
}

/// Reads an APRR checkpoint: format, version, both configs, finite weights that fit them.
pub fn load_aprr_checkpoint(path: &Path, device: &Device) -> PolicyResult<(AprrNet, AprrMeta)> {
    let header = read_header(path)?;
    let policy = meta_of_format(path, &header, APRR_FORMAT, APRR_VERSION)?;
    let m = header.metadata(path)?;
    let text = m
        .get("decision_config")
        .ok_or_else(|| bad(path, "metadata field `decision_config` is missing".into()))?;
    let decision: DecisionConfig =
        toml::from_str(text).map_err(|e| bad(path, format!("decision_config: {e}")))?;
    decision.validate().map_err(|e| bad(path, e))?;
    check_finite_weights(path, &header)?;
    let mut net = AprrNet {
        explorer: ActorCritic::new(&policy.net, device),
        decision: DecisionNet::new(&decision, policy.net.hidden, device),
    };
    let mut store = SafetensorsStore::from_file(path).validate(true);
    net.load_from(&mut store)
        .map_err(|e| bad(path, format!("weights do not fit the configs: {e}")))?;
    Ok((net, AprrMeta { policy, decision }))
}

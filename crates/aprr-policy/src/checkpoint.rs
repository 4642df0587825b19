//! Network checkpoints as safetensors files (burn's store). The file's metadata carries the format
//! name and version, the network config (TOML), and the training progress, so a checkpoint loads
//! on its own: the shipped `models/rl_star.safetensors` is one.

use crate::actor_critic::ActorCritic;
use crate::error::{PolicyError, PolicyResult};
use crate::net_config::NetConfig;
use burn::prelude::*;
use burn::store::{ModuleSnapshot, SafetensorsStore};
use std::collections::BTreeMap;
use std::path::Path;

/// The format name written to every checkpoint.
pub const CHECKPOINT_FORMAT: &str = "aprr-policy";
/// The version of the format this build reads and writes.
pub const CHECKPOINT_VERSION: u32 = 1;

/// What a checkpoint says about itself.
#[derive(Clone, Debug, PartialEq)]
pub struct CheckpointMeta {
    /// The network's sizes.
    pub net: NetConfig,
    /// Environment steps trained on.
    pub env_steps: u64,
    /// PPO updates done.
    pub updates: u64,
    /// Free-form description (the training config's name).
    pub note: String,
}

/// Writes `model` and `meta` to `path` (atomically: a scratch file renamed into place).
pub fn save_checkpoint(
    path: &Path,
    model: &ActorCritic,
    meta: &CheckpointMeta,
) -> PolicyResult<()> {
    let net = toml::to_string(&meta.net).map_err(|e| PolicyError::Config(e.to_string()))?;
    let mut store = SafetensorsStore::from_file(path)
        .overwrite(true)
        .metadata("aprr_format", CHECKPOINT_FORMAT)
        .metadata("aprr_format_version", CHECKPOINT_VERSION.to_string())
        .metadata("net_config", net)
        .metadata("env_steps", meta.env_steps.to_string())
        .metadata("updates", meta.updates.to_string())
        .metadata("note", meta.note.clone());
    model.save_into(&mut store).map_err(|e| PolicyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    sort_metadata(path)
}

/// Rewrites the header of the safetensors file at `path` with its `__metadata__` entries in
/// sorted order, so that the same model and metadata give the same bytes (burn's store collects
/// the metadata in a hash map, whose order changes from one map to the next). The header keeps
/// its length (the same entries, reordered), so the data does not move.
pub(crate) fn sort_metadata(path: &Path) -> PolicyResult<()> {
    let mut header = read_header(path)?;
    let sorted = header.metadata(path)?;
    let meta = serde_json::to_value(sorted).map_err(|e| bad(path, e.to_string()))?;
    header.json.insert("__metadata__".to_string(), meta);
    let mut text = serde_json::to_vec(&header.json).map_err(|e| bad(path, e.to_string()))?;
    let len = header.data_start - 8;
    if text.len() > len {
        return Err(bad(
            path,
            "the sorted header is longer than the written one".into(),
        ));
    }
    text.resize(len, b' ');
    header.bytes[8..header.data_start].copy_from_slice(&text);
    aprr_run_dir::atomic_write(path, &header.bytes).map_err(|e| PolicyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Reads a checkpoint: checks its format and version, builds the network its config describes
/// and loads the weights, failing with the field at fault on any mismatch.
pub fn load_checkpoint(
    path: &Path,
    device: &Device,
) -> PolicyResult<(ActorCritic, CheckpointMeta)> {
    let header = read_header(path)?;
    let meta = meta_of(path, &header)?;
    check_finite_weights(path, &header)?;
    let mut model = ActorCritic::new(&meta.net, device);
    let mut store = SafetensorsStore::from_file(path).validate(true);
    model
        .load_from(&mut store)
        .map_err(|e| bad(path, format!("weights do not fit net_config: {e}")))?;
    Ok((model, meta))
}

/// Loads the weights of the checkpoint at `path` into `model`, a network of config `net` that
/// may differ from the checkpoint's in the STOP head only ([`NetConfig::same_trunk`]): a head
/// the checkpoint lacks keeps `model`'s weights (a STOP head trained on top of a finished
/// policy).
pub fn load_trunk_weights(
    path: &Path,
    model: &mut ActorCritic,
    net: &NetConfig,
) -> PolicyResult<CheckpointMeta> {
    let header = read_header(path)?;
    let meta = meta_of(path, &header)?;
    if !meta.net.same_trunk(net) {
        return Err(bad(
            path,
            "its net_config differs from this network's beyond stop_head".to_string(),
        ));
    }
    check_finite_weights(path, &header)?;
    let mut store = SafetensorsStore::from_file(path)
        .validate(true)
        .allow_partial(meta.net.stop_head != net.stop_head);
    model
        .load_from(&mut store)
        .map_err(|e| bad(path, format!("weights do not fit net_config: {e}")))?;
    Ok(meta)
}

/// Reads and checks the metadata of a checkpoint without its weights.
pub fn read_meta(path: &Path) -> PolicyResult<CheckpointMeta> {
    meta_of(path, &read_header(path)?)
}

/// The checked metadata of the checkpoint at `path` whose header is `header`.
fn meta_of(path: &Path, header: &Header) -> PolicyResult<CheckpointMeta> {
    meta_of_format(path, header, CHECKPOINT_FORMAT, CHECKPOINT_VERSION)
}

/// The format name of the checkpoint at `path` (`aprr-policy`, `aprr-explore`), read from its
/// metadata without checking anything else.
pub fn checkpoint_format(path: &Path) -> PolicyResult<String> {
    let header = read_header(path)?;
    let m = header.metadata(path)?;
    m.get("aprr_format")
        .cloned()
        .ok_or_else(|| bad(path, "metadata field `aprr_format` is missing".to_string()))
}

/// As [`meta_of`], for a file of `format` at `version`.
pub(crate) fn meta_of_format(
    path: &Path,
    header: &Header,
    want_format: &str,
    want_version: u32,
) -> PolicyResult<CheckpointMeta> {
    let m = header.metadata(path)?;
    let get = |k: &str| {
        m.get(k)
            .ok_or_else(|| bad(path, format!("metadata field `{k}` is missing")))
    };
    let format = get("aprr_format")?;
    if format != want_format {
        return Err(bad(
            path,
            format!("aprr_format is `{format}`, expected `{want_format}`"),
        ));
    }
    let version = get("aprr_format_version")?;
    if version.parse::<u32>().ok() != Some(want_version) {
        return Err(bad(
            path,
            format!("aprr_format_version is `{version}`, expected `{want_version}`"),
        ));
    }
    let net: NetConfig =
        toml::from_str(get("net_config")?).map_err(|e| bad(path, format!("net_config: {e}")))?;
    net.validate().map_err(|e| bad(path, e))?;
    let number = |k: &str| -> PolicyResult<u64> {
        let v = get(k)?;
        v.parse()
            .map_err(|_| bad(path, format!("{k} is `{v}`, expected a whole number")))
    };
    Ok(CheckpointMeta {
        net,
        env_steps: number("env_steps")?,
        updates: number("updates")?,
        note: m.get("note").cloned().unwrap_or_default(),
    })
}

/// A safetensors file read whole: an 8-byte little-endian header length, a JSON header (tensor
/// name -> dtype, shape, data offsets; `__metadata__`), then the data.
pub(crate) struct Header {
    bytes: Vec<u8>,
    json: serde_json::Map<String, serde_json::Value>,
    /// Where the data section starts in `bytes`.
    data_start: usize,
}

pub(crate) fn read_header(path: &Path) -> PolicyResult<Header> {
    let bytes = std::fs::read(path).map_err(|e| PolicyError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let not_safetensors = || bad(path, "not a safetensors file (bad header)".to_string());
    let len: [u8; 8] = bytes
        .get(..8)
        .and_then(|b| b.try_into().ok())
        .ok_or_else(not_safetensors)?;
    let data_start = 8usize.saturating_add(u64::from_le_bytes(len) as usize);
    let header = bytes.get(8..data_start).ok_or_else(not_safetensors)?;
    let json = match serde_json::from_slice(header) {
        Ok(serde_json::Value::Object(m)) => m,
        _ => return Err(not_safetensors()),
    };
    Ok(Header {
        bytes,
        json,
        data_start,
    })
}

impl Header {
    /// The string entries of `__metadata__`.
    pub(crate) fn metadata(&self, path: &Path) -> PolicyResult<BTreeMap<String, String>> {
        let meta = self
            .json
            .get("__metadata__")
            .and_then(|m| m.as_object())
            .ok_or_else(|| bad(path, "no __metadata__: not an aprr checkpoint".to_string()))?;
        Ok(meta
            .iter()
            .filter_map(|(k, v)| v.as_str().map(|s| (k.clone(), s.to_string())))
            .collect())
    }
}

/// Fails naming the first F32 tensor that holds a NaN or an infinity (a diverged training run),
/// so such weights never reach an evaluation.
pub(crate) fn check_finite_weights(path: &Path, header: &Header) -> PolicyResult<()> {
    let not_safetensors = || bad(path, "not a safetensors file (bad header)".to_string());
    let tensors = header.json.iter().filter(|(k, _)| *k != "__metadata__");
    for (name, t) in tensors {
        if t.get("dtype").and_then(|d| d.as_str()) != Some("F32") {
            continue;
        }
        let (from, to) = t
            .get("data_offsets")
            .and_then(|o| o.as_array())
            .and_then(|o| Some((o.first()?.as_u64()?, o.get(1)?.as_u64()?)))
            .ok_or_else(not_safetensors)?;
        let start = header.data_start;
        let data = header
            .bytes
            .get(start + from as usize..start + to as usize)
            .ok_or_else(not_safetensors)?;
        let non_finite = data
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .find(|v| !v.is_finite());
        if let Some(v) = non_finite {
            return Err(bad(
                path,
                format!("tensor `{name}` holds {v}: the weights are not finite (a diverged run?)"),
            ));
        }
    }
    Ok(())
}

pub(crate) fn bad(path: &Path, message: String) -> PolicyError {
    PolicyError::Checkpoint {
        path: path.display().to_string(),
        message,
    }
}

//! Training checkpoints: a directory with the network (burnpack, which keeps the parameter ids
//! the optimizer state is keyed by, and safetensors for evaluation), the Adam state, and the
//! trainer's state (counters, RNG position, LSTM states, the environments' snapshot). Written to
//! a scratch directory and renamed into place, so a crash mid-save leaves the previous one.

use crate::error::{TrainError, TrainResult, io_error};
use crate::train_config::TrainConfig;
use crate::trainer::{Trainer, TrainerState};
use crate::vec_env::VecEnv;
use aprr_policy::burn::optim::AdamConfig;
use aprr_policy::burn::store::{BurnpackStore, ModuleSnapshot};
use aprr_policy::{ActorCritic, CheckpointMeta, save_checkpoint};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of the training checkpoint layout.
pub const TRAIN_CHECKPOINT_VERSION: u32 = 1;

/// `trainer.json`: what a checkpoint holds besides the networks and the optimizer.
#[derive(Serialize, Deserialize)]
pub(crate) struct TrainerFile {
    pub(crate) format_version: u32,
    pub(crate) config: TrainConfig,
    pub(crate) state: TrainerState,
    pub(crate) envs: serde_json::Value,
}

/// Writes `trainer`'s checkpoint to `dir` (replacing the one there).
pub fn save_train_checkpoint<E: VecEnv>(trainer: &Trainer<E>, dir: &Path) -> TrainResult<()> {
    let tmp = scratch_dir(dir)?;
    let (model, optimizer, state, envs) = trainer.parts();
    let mut store = BurnpackStore::from_file(tmp.join("model.bpk")).overwrite(true);
    model
        .save_into(&mut store)
        .map_err(io_error(&tmp.join("model.bpk")))?;
    optimizer
        .save(tmp.join("optimizer.bpk"))
        .map_err(io_error(&tmp.join("optimizer.bpk")))?;
    let config = trainer.config().clone();
    let meta = CheckpointMeta {
        net: config.net.clone(),
        env_steps: state.env_steps,
        updates: state.updates,
        note: format!("PPO, task perception {}", config.task.perception.name()),
    };
    save_checkpoint(&tmp.join("model.safetensors"), model, &meta)?;
    let file = TrainerFile {
        format_version: TRAIN_CHECKPOINT_VERSION,
        config,
        state,
        envs: envs.snapshot(),
    };
    let path = tmp.join("trainer.json");
    std::fs::write(&path, serde_json::to_vec(&file).expect("serialisable"))
        .map_err(io_error(&path))?;
    swap_into_place(&tmp, dir)
}

/// A fresh scratch directory beside `dir` (`dir.tmp`, emptied) for the next checkpoint.
pub(crate) fn scratch_dir(dir: &Path) -> TrainResult<std::path::PathBuf> {
    let tmp = dir.with_extension("tmp");
    if tmp.exists() {
        std::fs::remove_dir_all(&tmp).map_err(io_error(&tmp))?;
    }
    std::fs::create_dir_all(&tmp).map_err(io_error(&tmp))?;
    Ok(tmp)
}

/// Moves the finished checkpoint `tmp` to `dir`: the old checkpoint moves aside, the new one
/// in, then the old one goes. A crash at any point leaves a whole checkpoint under `dir` or
/// `dir.old` (which loading falls back to).
pub(crate) fn swap_into_place(tmp: &Path, dir: &Path) -> TrainResult<()> {
    let old = dir.with_extension("old");
    if dir.exists() {
        if old.exists() {
            std::fs::remove_dir_all(&old).map_err(io_error(&old))?;
        }
        std::fs::rename(dir, &old).map_err(io_error(&old))?;
    }
    std::fs::rename(tmp, dir).map_err(io_error(dir))?;
    if old.exists() {
        std::fs::remove_dir_all(&old).map_err(io_error(&old))?;
    }
    Ok(())
}

/// Reads `dir/trainer.json` of layout `version`, checks that it was trained with `config` (the
/// step budget and checkpoint interval aside), and returns it with its RNG word position.
pub(crate) fn read_trainer_file(
    dir: &Path,
    config: &TrainConfig,
    version: u32,
) -> TrainResult<(TrainerFile, u128)> {
    let bad = |message: String| TrainError::Resume {
        path: dir.display().to_string(),
        message,
    };
    let path = dir.join("trainer.json");
    let bytes = std::fs::read(&path).map_err(|e| bad(format!("trainer.json: {e}")))?;
    let file: TrainerFile =
        serde_json::from_slice(&bytes).map_err(|e| bad(format!("trainer.json: {e}")))?;
    if file.format_version != version {
        return Err(bad(format!(
            "format_version is {}, expected {version}",
            file.format_version
        )));
    }
    let comparable = |c: &TrainConfig| TrainConfig {
        total_env_steps: 0,
        checkpoint_every: 1,
        snapshot_every: 0,
        ..c.clone()
    };
    if comparable(&file.config) != comparable(config) {
        return Err(bad(
            "the checkpoint was trained with another config (only total_env_steps, \
             checkpoint_every and snapshot_every may change on resume)"
                .into(),
        ));
    }
    let word_pos: u128 = file
        .state
        .rng
        .2
        .parse()
        .map_err(|_| bad("bad rng word position".into()))?;
    Ok((file, word_pos))
}

/// The checkpoint directory to load: `dir`, or `dir.old` when a crash between the two renames of
/// [`save_train_checkpoint`] left only that one whole.
pub fn whole_checkpoint_dir(dir: &Path) -> std::path::PathBuf {
    let old = dir.with_extension("old");
    if !dir.join("trainer.json").exists() && old.join("trainer.json").exists() {
        return old;
    }
    dir.to_path_buf()
}

/// Loads the checkpoint in `dir` into `trainer` (made with the same config, the step budget and
/// checkpoint interval aside).
pub fn load_train_checkpoint<E: VecEnv>(trainer: &mut Trainer<E>, dir: &Path) -> TrainResult<()> {
    let dir = &whole_checkpoint_dir(dir);
    let bad = |message: String| TrainError::Resume {
        path: dir.display().to_string(),
        message,
    };
    let (file, word_pos) = read_trainer_file(dir, trainer.config(), TRAIN_CHECKPOINT_VERSION)?;
    let mut model = ActorCritic::new(&file.config.net, trainer.device());
    let mut store = BurnpackStore::from_file(dir.join("model.bpk")).validate(true);
    model
        .load_from(&mut store)
        .map_err(|e| bad(format!("model.bpk: {e}")))?;
    let optimizer = AdamConfig::new()
        .with_epsilon(file.config.optimizer.adam_eps)
        .init()
        .load(dir.join("optimizer.bpk"))
        .map_err(|e| bad(format!("optimizer.bpk: {e}")))?;
    trainer.envs_mut().restore(&file.envs)?;
    trainer.restore_parts(model, optimizer, file.state, word_pos);
    Ok(())
}

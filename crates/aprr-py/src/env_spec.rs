//! The arguments every environment constructor takes from Python, checked: a bad value is a
//! `ValueError` naming the argument, the value and what is allowed.

use crate::episode_stream::EpisodeStream;
use crate::error::{AprrPyError, AprrPyResult};
use crate::sim_env::SimEnv;
use aprr_perception::PerceptionMode;
use aprr_sim::{Episode, HomeLibrary, SimConfig, load_episodes_checked};
use aprr_types::{Action, Split};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// Largest accepted vector-environment size.
pub const MAX_ENVS: usize = 1024;
/// Largest accepted thread count.
pub const MAX_THREADS: usize = 256;

/// Parses a split name.
pub fn parse_split(split: &str) -> AprrPyResult<Split> {
    match split {
        "train" => Ok(Split::Train),
        "val" => Ok(Split::Val),
        other => Err(AprrPyError::Invalid(format!(
            "split: {other:?} is not a split; expected \"train\" or \"val\""
        ))),
    }
}

/// Parses a perception mode (`None`: no goal masks).
pub fn parse_perception(perception: Option<&str>) -> AprrPyResult<Option<PerceptionMode>> {
    match perception {
        None | Some("none") => Ok(None),
        Some("gt") => Ok(Some(PerceptionMode::Gt)),
        Some("sim-detector") => Ok(Some(PerceptionMode::SimDetector)),
        Some(other) => Err(AprrPyError::Invalid(format!(
            "perception: {other:?} is not a perception mode; expected \"gt\", \"sim-detector\" \
             or None (no goal masks)"
        ))),
    }
}

/// The simulator config rendering at `(height, width)`, checked.
pub fn sim_config(resolution: (usize, usize)) -> AprrPyResult<SimConfig> {
    let mut sim = SimConfig::default();
    (sim.camera.height, sim.camera.width) = resolution;
    sim.camera.validate().map_err(|e| {
        AprrPyError::Invalid(format!("resolution {resolution:?} (height, width): {e}"))
    })?;
    Ok(sim)
}

/// Checks a count argument against `1..=max`.
pub fn check_count(name: &str, value: usize, max: usize) -> AprrPyResult<()> {
    if value == 0 || value > max {
        return Err(AprrPyError::Invalid(format!(
            "{name}: {value} is out of range; expected 1..={max}"
        )));
    }
    Ok(())
}

/// The episodes of `file` (checked against the homes), all of `split`.
pub fn file_episodes(
    file: &Path,
    split: Split,
    library: &HomeLibrary,
) -> AprrPyResult<Vec<Episode>> {
    let episodes = load_episodes_checked(file, library)?;
    if episodes.is_empty() {
        return Err(AprrPyError::Invalid(format!(
            "episodes_file: {} holds no episodes",
            file.display()
        )));
    }
    if let Some(e) = episodes.iter().find(|e| e.split != split) {
        return Err(AprrPyError::Invalid(format!(
            "episodes_file: {} holds episode {} of another split than {split:?}",
            file.display(),
            e.id.0
        )));
    }
    Ok(episodes)
}

/// The thread count: `threads`, or by default one per environment up to rayon's thread count
/// (the cores, or `RAYON_NUM_THREADS`); checked against `1..=MAX_THREADS`.
pub fn thread_count(threads: Option<usize>, num_envs: usize) -> AprrPyResult<usize> {
    let threads = threads.unwrap_or_else(|| num_envs.min(rayon::current_num_threads()));
    check_count("threads", threads, MAX_THREADS)?;
    Ok(threads)
}

/// Checks a batch of action indices.
pub fn parse_actions(actions: &[i64], n: usize) -> AprrPyResult<Vec<Action>> {
    if actions.len() != n {
        return Err(AprrPyError::Invalid(format!(
            "actions: {} given for {n} environment(s); expected one per environment",
            actions.len()
        )));
    }
    actions
        .iter()
        .map(|&a| {
            usize::try_from(a)
                .ok()
                .and_then(Action::from_index)
                .ok_or_else(|| {
                    AprrPyError::Invalid(format!(
                        "action {a} is not an action; expected 0 (STOP), 1 (MOVE_FORWARD), \
                         2 (TURN_LEFT) or 3 (TURN_RIGHT)"
                    ))
                })
        })
        .collect()
}

/// The environments of a vector environment (arguments as Python gives them, checked):
/// environment `i` of `num_envs` plays positions `i, i + num_envs, ...` of its stream, with
/// colour when `rgb`. Also says whether they perceive (their observations hold the goal masks).
pub fn build_envs(
    num_envs: usize,
    split: &str,
    resolution: (usize, usize),
    perception: Option<&str>,
    seed: u64,
    episodes_file: Option<PathBuf>,
    rgb: bool,
) -> AprrPyResult<(Vec<SimEnv>, bool)> {
    check_count("num_envs", num_envs, MAX_ENVS)?;
    let split = parse_split(split)?;
    let mode = parse_perception(perception)?;
    let sim = sim_config(resolution)?;
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let listed = episodes_file
        .map(|f| file_episodes(&f, split, &library))
        .transpose()?;
    let n = num_envs as u64;
    let envs = (0..n)
        .map(|i| {
            let stream = EpisodeStream::new(&library, split, listed.clone(), seed, i, n)?;
            SimEnv::new(library.clone(), sim.clone(), mode, stream, rgb)
        })
        .collect::<AprrPyResult<Vec<_>>>()?;
    Ok((envs, mode.is_some()))
}

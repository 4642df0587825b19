//! The arguments every environment constructor takes from Python, checked: a bad value is a
//! `ValueError` naming the argument, the value and what is allowed.

use crate::error::{AprrPyError, AprrPyResult};
use aprr_perception::PerceptionMode;
use aprr_sim::{Episode, HomeLibrary, SimConfig, load_episodes_checked};
use aprr_types::Split;
use std::path::Path;

/// Largest accepted vector-environment size.
pub const MAX_ENVS: usize = 1024;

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

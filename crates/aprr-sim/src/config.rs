//! Simulator configuration with docs/TASK.md defaults; loaded from TOML (`configs/sim.toml`).

use crate::error::{SimError, SimResult};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Head camera (TASK.md section 1, Stretch in OVMM; default resolution of the built-in benchmark).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraConfig {
    /// Image height in pixels (160, the built-in benchmark's default; OVMM's camera is 640).
    pub height: usize,
    /// Image width in pixels (120, the built-in benchmark's default; OVMM's camera is 480).
    pub width: usize,
    /// Horizontal field of view in degrees (42, OVMM Stretch head camera).
    pub hfov_deg: f32,
    /// Camera height above the floor in metres (1.31, OVMM).
    pub height_m: f32,
    /// Camera pitch in degrees, negative looks down (-30, OVMM).
    pub tilt_deg: f32,
    /// Depth beyond which returns are clipped, metres (10, OVMM).
    pub max_depth_m: f32,
}

/// Navigation and motion (TASK.md sections 1 and 3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NavConfig {
    /// Navigable-grid cell size in metres (0.05, TASK.md section 3).
    pub cell_m: f32,
    /// Agent radius for collision in metres (0.3, OVMM).
    pub agent_radius_m: f32,
    /// Agent height in metres: solids starting below it block the agent (1.41, Stretch in OVMM).
    pub agent_height_m: f32,
    /// MOVE_FORWARD step in metres (0.25, OVMM).
    pub forward_m: f32,
    /// TURN_LEFT / TURN_RIGHT angle in degrees (30 in exploration, paper; 15 in the last mile).
    pub turn_deg: f32,
}

/// Episode definition (TASK.md section 1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EpisodeConfig {
    /// Step limit of an episode (800, paper).
    pub max_steps: u32,
    /// Spacing of the viewpoint grid in metres (0.15, OVMM).
    pub viewpoint_grid_m: f32,
    /// Viewpoints lie within this distance of the object, metres (1.0, OVMM).
    pub viewpoint_max_distance_m: f32,
    /// Minimum fraction of a 160x120 frame the object covers from a viewpoint (0.001, OVMM).
    pub viewpoint_min_coverage: f32,
    /// Success needs the agent this close to a viewpoint, metres (0.1, OVMM).
    pub success_distance_m: f32,
    /// Success needs the target to cover this fraction of the final frame (0.001, OVMM).
    pub success_min_coverage: f32,
    /// Start poses are at least this geodesic distance from every viewpoint, metres (3.0, TASK.md).
    pub min_start_geodesic_m: f32,
    /// Oriented success needs |yaw - viewpoint yaw| below this, degrees (15, paper Eq. 9).
    pub oriented_success_deg: f32,
}

/// The whole simulator configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Head camera.
    pub camera: CameraConfig,
    /// Navigation and motion.
    pub nav: NavConfig,
    /// Episode definition.
    pub episode: EpisodeConfig,
}

impl Default for CameraConfig {
    fn default() -> Self {
        Self {
            height: 160,
            width: 120,
            hfov_deg: 42.0,
            height_m: 1.31,
            tilt_deg: -30.0,
            max_depth_m: 10.0,
        }
    }
}

impl Default for NavConfig {
    fn default() -> Self {
        Self {
            cell_m: 0.05,
            agent_radius_m: 0.3,
            agent_height_m: 1.41,
            forward_m: 0.25,
            turn_deg: 30.0,
        }
    }
}

impl Default for EpisodeConfig {
    fn default() -> Self {
        Self {
            max_steps: 800,
            viewpoint_grid_m: 0.15,
            viewpoint_max_distance_m: 1.0,
            viewpoint_min_coverage: 0.001,
            success_distance_m: 0.1,
            success_min_coverage: 0.001,
            min_start_geodesic_m: 3.0,
            oriented_success_deg: 15.0,
        }
    }
}

/// Largest accepted image side in pixels (a 4096 x 4096 frame is already 64 MB of buffers).
pub const MAX_IMAGE_SIDE: usize = 4096;

impl CameraConfig {
    /// Checks that every field is in its meaningful range.
    pub fn validate(&self) -> SimResult<()> {
        for (field, v) in [("camera.height", self.height), ("camera.width", self.width)] {
            if v == 0 || v > MAX_IMAGE_SIDE {
                return Err(SimError::Config {
                    field: field.into(),
                    message: format!("is {v}, expected 1..={MAX_IMAGE_SIDE} pixels"),
                });
            }
        }
        check_range("camera.hfov_deg", self.hfov_deg, 1.0, 179.0)?;
        check_range("camera.height_m", self.height_m, 0.1, 2.4)?;
        check_range("camera.tilt_deg", self.tilt_deg, -89.0, 89.0)?;
        check_range("camera.max_depth_m", self.max_depth_m, 0.1, 1000.0)
    }
}

impl SimConfig {
    /// Reads a TOML file (and the `base` files it names); missing fields take their defaults, unknown fields are errors.
    pub fn from_toml_file(path: &Path) -> SimResult<Self> {
        let config: SimConfig = aprr_config::load_toml(path).map_err(|e| match e {
            aprr_config::ConfigFileError::Read { path, message } => SimError::Io { path, message },
            aprr_config::ConfigFileError::Invalid { path, message } => SimError::Config {
                field: path,
                message,
            },
        })?;
        config.validate()?;
        Ok(config)
    }

    /// Checks every field.
    pub fn validate(&self) -> SimResult<()> {
        self.camera.validate()?;
        let n = &self.nav;
        check_range("nav.cell_m", n.cell_m, 0.01, 0.5)?;
        check_range("nav.agent_radius_m", n.agent_radius_m, 0.05, 1.0)?;
        check_range("nav.agent_height_m", n.agent_height_m, 0.2, 2.4)?;
        check_range("nav.forward_m", n.forward_m, 0.01, 2.0)?;
        check_range("nav.turn_deg", n.turn_deg, 1.0, 180.0)?;
        let e = &self.episode;
        if e.max_steps == 0 {
            return Err(SimError::Config {
                field: "episode.max_steps".into(),
                message: "must be > 0".into(),
            });
        }
        check_range("episode.viewpoint_grid_m", e.viewpoint_grid_m, 0.01, 1.0)?;
        check_range(
            "episode.viewpoint_max_distance_m",
            e.viewpoint_max_distance_m,
            0.1,
            5.0,
        )?;
        check_range(
            "episode.viewpoint_min_coverage",
            e.viewpoint_min_coverage,
            0.0,
            1.0,
        )?;
        check_range("episode.success_distance_m", e.success_distance_m, 0.0, 5.0)?;
        check_range(
            "episode.success_min_coverage",
            e.success_min_coverage,
            0.0,
            1.0,
        )?;
        check_range(
            "episode.min_start_geodesic_m",
            e.min_start_geodesic_m,
            0.0,
            50.0,
        )?;
        check_range(
            "episode.oriented_success_deg",
            e.oriented_success_deg,
            0.0,
            180.0,
        )
    }
}

fn check_range(field: &str, v: f32, lo: f32, hi: f32) -> SimResult<()> {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err(SimError::Config {
            field: field.into(),
            message: format!("is {v}, expected {lo}..={hi}"),
        })
    }
}

/// Parses a `HEIGHTxWIDTH` resolution such as `160x120` (portrait, like the Stretch head camera).
pub fn parse_resolution(s: &str) -> SimResult<(usize, usize)> {
    let bad = |why: &str| SimError::Config {
        field: "resolution".into(),
        message: format!(
            "`{s}` {why}; expected HEIGHTxWIDTH with sides 1..={MAX_IMAGE_SIDE}, e.g. 160x120"
        ),
    };
    let (h, w) = s.split_once(['x', 'X']).ok_or_else(|| bad("has no `x`"))?;
    let h: usize = h
        .trim()
        .parse()
        .map_err(|_| bad("has a non-numeric height"))?;
    let w: usize = w
        .trim()
        .parse()
        .map_err(|_| bad("has a non-numeric width"))?;
    if h == 0 || w == 0 || h > MAX_IMAGE_SIDE || w > MAX_IMAGE_SIDE {
        return Err(bad("is out of range"));
    }
    Ok((h, w))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_resolutions_parse() {
        SimConfig::default().validate().unwrap();
        assert_eq!(parse_resolution("160x120").unwrap(), (160, 120));
        for bad in ["0x0", "160", "axb", "100000x10", "-1x5"] {
            assert!(parse_resolution(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn bad_fields_are_named() {
        let mut c = SimConfig::default();
        c.camera.hfov_deg = 0.0;
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains("camera.hfov_deg"), "{e}");
        let err = toml::from_str::<SimConfig>("[camera]\nheigth = 3\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("heigth"), "{err}");
    }
}

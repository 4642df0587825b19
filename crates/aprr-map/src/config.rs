//! Map and planner configuration (`configs/map.toml`), defaults from home-robot's OVMM heuristic
//! agent (TASK.md section 5).

use crate::error::{MapError, MapResult};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The head camera as the robot knows it (a sensor specification, not ground truth).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CameraIntrinsics {
    /// Horizontal field of view, degrees (42, OVMM Stretch).
    pub hfov_deg: f32,
    /// Camera height, metres (1.31, OVMM).
    pub height_m: f32,
    /// Camera pitch, degrees, negative down (-30, OVMM).
    pub tilt_deg: f32,
}

/// The semantic map.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MapConfig {
    /// Cell edge, metres (0.05, home-robot).
    pub cell_m: f32,
    /// Global map side in cells (960 = 48 m, home-robot).
    pub global_cells: usize,
    /// Local map side in cells (480, home-robot).
    pub local_cells: usize,
    /// Vision range in cells (100 = 5 m, home-robot).
    pub vision_range_cells: usize,
    /// Depth points used per frame, rows (160, home-robot's 640 / 4).
    pub depth_rows: usize,
    /// Depth points used per frame, columns (120).
    pub depth_cols: usize,
    /// Depth beyond which points are ignored, metres (3.5, home-robot).
    pub max_depth_m: f32,
    /// Points below this height are floor, metres (0.1, home-robot).
    pub obstacle_min_m: f32,
    /// Points above camera height plus this are ignored, metres (0.01, home-robot).
    pub obstacle_above_camera_m: f32,
    /// Explored disk around the agent, metres (0.5, home-robot).
    pub explored_radius_m: f32,
    /// Been-close disk around the agent, metres (1.0, home-robot).
    pub been_close_radius_m: f32,
    /// Apply a 3x3 median filter to the depth points (true, home-robot).
    pub median_filter: bool,
    /// Half window tau of the path density D (Eq. 4), cells (ours: 5, a 55 cm window).
    pub density_tau: usize,
    /// The camera.
    pub camera: CameraIntrinsics,
}

/// The fast-marching planner (home-robot's discrete planner).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// Obstacle dilation, cells (3, home-robot).
    pub dilation_cells: usize,
    /// Dilation used when replanning after a failure, cells (1, home-robot).
    pub replan_dilation_cells: usize,
    /// Goal region around goal cells, metres (0.5, home-robot).
    pub goal_radius_m: f32,
    /// Radius of the short-term goal ring, cells (5, home-robot).
    pub step_ring_cells: usize,
    /// Turn angle, degrees: turn when the heading error exceeds half of it (30, paper).
    pub turn_deg: f32,
    /// Cells kept free around the agent so it can always plan from where it stands (2).
    pub clear_around_agent_cells: usize,
}

impl Default for CameraIntrinsics {
    fn default() -> Self {
        Self {
            hfov_deg: 42.0,
            height_m: 1.31,
            tilt_deg: -30.0,
        }
    }
}

impl Default for MapConfig {
    fn default() -> Self {
        Self {
            cell_m: 0.05,
            global_cells: 960,
            local_cells: 480,
            vision_range_cells: 100,
            depth_rows: 160,
            depth_cols: 120,
            max_depth_m: 3.5,
            obstacle_min_m: 0.1,
            obstacle_above_camera_m: 0.01,
            explored_radius_m: 0.5,
            been_close_radius_m: 1.0,
            median_filter: true,
            density_tau: 5,
            camera: CameraIntrinsics::default(),
        }
    }
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            dilation_cells: 3,
            replan_dilation_cells: 1,
            goal_radius_m: 0.5,
            step_ring_cells: 5,
            turn_deg: 30.0,
            clear_around_agent_cells: 2,
        }
    }
}

fn range(e: aprr_config::RangeError) -> MapError {
    MapError::Config {
        field: e.field,
        message: format!("is {}, expected {}", e.value, e.expected),
    }
}

impl MapConfig {
    /// Checks every field (fields named `map.*`).
    pub fn validate(&self) -> MapResult<()> {
        use aprr_config::{check_count, check_f32};
        check_f32("map.cell_m", self.cell_m, 0.005, 1.0).map_err(range)?;
        check_count("map.global_cells", self.global_cells, 16, 8192).map_err(range)?;
        check_count("map.local_cells", self.local_cells, 16, self.global_cells).map_err(range)?;
        check_count(
            "map.vision_range_cells",
            self.vision_range_cells,
            1,
            self.local_cells,
        )
        .map_err(range)?;
        check_count("map.depth_rows", self.depth_rows, 1, 4096).map_err(range)?;
        check_count("map.depth_cols", self.depth_cols, 1, 4096).map_err(range)?;
        check_f32("map.max_depth_m", self.max_depth_m, 0.1, 100.0).map_err(range)?;
        check_f32("map.obstacle_min_m", self.obstacle_min_m, 0.0, 3.0).map_err(range)?;
        check_f32(
            "map.obstacle_above_camera_m",
            self.obstacle_above_camera_m,
            -3.0,
            3.0,
        )
        .map_err(range)?;
        check_f32("map.explored_radius_m", self.explored_radius_m, 0.0, 10.0).map_err(range)?;
        check_f32(
            "map.been_close_radius_m",
            self.been_close_radius_m,
            0.0,
            10.0,
        )
        .map_err(range)?;
        check_count("map.density_tau", self.density_tau, 0, 100).map_err(range)?;
        let c = &self.camera;
        check_f32("map.camera.hfov_deg", c.hfov_deg, 1.0, 179.0).map_err(range)?;
        check_f32("map.camera.height_m", c.height_m, 0.05, 5.0).map_err(range)?;
        check_f32("map.camera.tilt_deg", c.tilt_deg, -89.0, 89.0).map_err(range)
    }
}

impl PlannerConfig {
    /// Checks every field (fields named `planner.*`).
    pub fn validate(&self) -> MapResult<()> {
        use aprr_config::{check_count, check_f32};
        check_count("planner.dilation_cells", self.dilation_cells, 0, 50).map_err(range)?;
        check_count(
            "planner.replan_dilation_cells",
            self.replan_dilation_cells,
            0,
            self.dilation_cells,
        )
        .map_err(range)?;
        check_f32("planner.goal_radius_m", self.goal_radius_m, 0.0, 10.0).map_err(range)?;
        check_count("planner.step_ring_cells", self.step_ring_cells, 1, 100).map_err(range)?;
        check_f32("planner.turn_deg", self.turn_deg, 1.0, 180.0).map_err(range)?;
        check_count(
            "planner.clear_around_agent_cells",
            self.clear_around_agent_cells,
            0,
            50,
        )
        .map_err(range)
    }
}

/// Both configurations, as stored in `configs/map.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, Default)]
#[serde(default, deny_unknown_fields)]
pub struct MapFile {
    /// The map.
    pub map: MapConfig,
    /// The planner.
    pub planner: PlannerConfig,
}

impl MapFile {
    /// Reads a TOML file and its `base` files (missing fields take defaults, unknown fields are errors).
    pub fn from_toml_file(path: &Path) -> MapResult<Self> {
        let f: Self = aprr_config::load_toml(path).map_err(|e| MapError::Config {
            field: e.path().to_string(),
            message: e.message().to_string(),
        })?;
        f.map
            .validate()
            .and_then(|()| f.planner.validate())
            .map_err(|e| e.in_file(path))?;
        Ok(f)
    }
}

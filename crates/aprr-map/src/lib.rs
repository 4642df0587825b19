//! What the agent knows about the world (TASK.md section 5): a 2D semantic map at 5 cm built from
//! depth, pose and detections, the paper's visit frequency F (Eq. 3) and path density D (Eq. 4),
//! frontiers, policy views (down-sampled global map, agent-centred local crop), and a
//! fast-marching planner that turns a goal on the map into a discrete action.
//!
//! The map lives in the episode-start frame, the frame of the GPS and compass sensors (x forward
//! and y left at the start, metres): this crate sees observations and detections only.

mod config;
mod ego_crop;
mod error;
mod lent_march;
mod map_image;
mod planner;
mod solve_inputs;

mod semantic_map;

/// The dilation cache that [`Planner::plan_with`] takes (planners of one map may share one).
pub use aprr_grid::DilationCache;
pub use config::{CameraIntrinsics, MapConfig, MapFile, PlannerConfig};
pub use ego_crop::{EgoCrop, EgoSamples};
pub use error::{MapError, MapResult};
pub use lent_march::LentMarch;
pub use map_image::{Overlay, map_image};
pub use planner::{GoalSpec, Plan, Planner};

pub use semantic_map::{Channel, SemanticMap};

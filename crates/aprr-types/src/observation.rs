//! What an agent observes each step. Nothing privileged lives here: the instance ids, the geodesic
//! distances and the viewpoints stay in the simulator's privileged type.

use crate::{DepthImage, Goal, RgbImage};

/// One egocentric observation (TASK.md section 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// Head camera colour image, `[H, W, 3]` u8.
    pub rgb: RgbImage,
    /// Head camera depth, `[H, W]` metres (z-depth, 0 = no return, clipped at the max depth).
    pub depth: DepthImage,
    /// Position relative to the episode start, in the start frame: `[forward, left]` metres
    /// (habitat's GPS sensor).
    pub gps: [f32; 2],
    /// Yaw relative to the episode start, radians in (-pi, pi], counter-clockwise positive
    /// (habitat's compass sensor).
    pub compass: f32,
    /// The instruction of the episode.
    pub goal: Goal,
    /// Steps taken so far in the episode (0 at reset).
    pub step: u32,
}

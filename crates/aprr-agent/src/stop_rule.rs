//! Facing a goal: the heading error from the agent to the nearest goal cell.

use aprr_map::SemanticMap;
use aprr_types::wrap_angle;
use glam::Vec2;

/// Heading error (rad, counter-clockwise positive) from the agent's yaw to the direction of the
/// nearest of `cells`, or `None` when there are none.
pub fn heading_error_to(map: &SemanticMap, cells: &[usize]) -> Option<f32> {
    let g = map.geometry();
    let pose = map.pose();
    let p = Vec2::new(pose.x, pose.y);
    let nearest = cells
        .iter()
        .map(|&k| g.center(k / g.cols, k % g.cols))
        .min_by(|a, b| {
            (*a - p)
                .length_squared()
                .total_cmp(&(*b - p).length_squared())
        })?;
    Some(wrap_angle((nearest - p).to_angle() - pose.yaw))
}

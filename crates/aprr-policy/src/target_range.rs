//! Where the target is, in metres, for the last-mile policy (ours, [`NetConfig::range_inputs`]):
//! the floor-plane range and bearing of the best target detection in this frame (its mask's
//! median-depth pixel cast back through the camera) and of the nearest target-object cell of
//! the agent's own map. A success needs the robot within about 1 m of the object (TASK.md
//! section 1); the image inputs show that only through a learned depth-under-mask read-out.
//!
//! [`NetConfig::range_inputs`]: crate::NetConfig::range_inputs

use aprr_map::{CameraIntrinsics, Channel, SemanticMap};
use aprr_perception::{Detections, GoalRole, Vocabulary};
use aprr_types::Observation;
use glam::{Vec2, Vec3};

/// Range inputs: for the frame and then the map, whether the target is there (1 / 0), its
/// range / [`RANGE_SCALE_M`] (at most [`MAX_RANGE_M`]) and its bearing / pi (left positive).
pub const RANGE_INPUTS: usize = 6;
/// Metres per unit of the range inputs.
const RANGE_SCALE_M: f32 = 2.0;
/// Ranges are clipped here, and map cells farther than this are not searched (m).
const MAX_RANGE_M: f32 = 4.0;

/// The range inputs of one step (the frame's pixels cast with the map's camera when a map is given).
pub fn range_inputs(
    obs: &Observation,
    detections: &Detections,
    vocabulary: &Vocabulary,
    map: Option<&SemanticMap>,
) -> [f32; RANGE_INPUTS] {
    let camera = map.map_or_else(CameraIntrinsics::default, |m| m.config().camera.clone());
    let frame =
        best_target(detections, vocabulary).and_then(|mask| frame_point(obs, mask, &camera));
    let cells = map.and_then(nearest_object_cell);
    let [a, b, c] = encode_point(frame);
    let [d, e, f] = encode_point(cells);
    [a, b, c, d, e, f]
}

/// The mask of the most confident target-object detection.
fn best_target<'a>(detections: &'a Detections, vocabulary: &Vocabulary) -> Option<&'a [u32]> {
    detections
        .items
        .iter()
        .filter(|d| vocabulary.role(d.category) == Some(GoalRole::Object))
        .max_by(|a, b| a.confidence.total_cmp(&b.confidence))
        .map(|d| d.mask.as_slice())
}

/// The agent-frame floor position (forward, left; m) of `mask`'s median-depth pixel.
fn frame_point(obs: &Observation, mask: &[u32], camera: &CameraIntrinsics) -> Option<Vec2> {
    let (w, h) = (obs.depth.width, obs.depth.height);
    let mut pixels: Vec<(f32, u32)> = mask
        .iter()
        .filter_map(|&p| obs.depth.data.get(p as usize).map(|&d| (d, p)))
        .filter(|&(d, _)| d > 0.0)
        .collect();
    if pixels.is_empty() {
        return None;
    }
    let mid = pixels.len() / 2;
    let (_, &mut (d, p), _) = pixels.select_nth_unstable_by(mid, |a, b| a.0.total_cmp(&b.0));
    let f = (w as f32 / 2.0) / (camera.hfov_deg.to_radians() / 2.0).tan();
    let (r, c) = ((p as usize / w) as f32, (p as usize % w) as f32);
    let (x, y) = (
        (c + 0.5 - w as f32 / 2.0) / f,
        -(r + 0.5 - h as f32 / 2.0) / f,
    );
    let (st, ct) = camera.tilt_deg.to_radians().sin_cos();
    // Camera axes in the agent frame (x forward, y left, z up), as the map casts them.
    let ray = Vec3::new(0.0, -1.0, 0.0) * x + Vec3::new(-st, 0.0, ct) * y + Vec3::new(ct, 0.0, st);
    let point = ray * d;
    Some(Vec2::new(point.x, point.y))
}

/// The agent-frame position (forward, left; m) of the map's nearest target-object cell within
/// [`MAX_RANGE_M`].
fn nearest_object_cell(map: &SemanticMap) -> Option<Vec2> {
    let g = map.geometry();
    let pose = map.pose();
    let here = Vec2::new(pose.x, pose.y);
    let (ar, ac) = g.cell_of(here)?;
    let reach = (MAX_RANGE_M / map.config().cell_m).ceil() as usize;
    let layer = map.layer(Channel::Object);
    let mut best: Option<(f32, Vec2)> = None;
    for r in ar.saturating_sub(reach)..(ar + reach + 1).min(g.rows) {
        for c in ac.saturating_sub(reach)..(ac + reach + 1).min(g.cols) {
            if layer[g.index(r, c)] == 0 {
                continue;
            }
            let v = g.center(r, c) - here;
            if best.is_none_or(|(d, _)| v.length_squared() < d) {
                best = Some((v.length_squared(), v));
            }
        }
    }
    let (s, co) = pose.yaw.sin_cos();
    best.map(|(_, v)| Vec2::new(co * v.x + s * v.y, co * v.y - s * v.x))
}

/// [present, range / scale, bearing / pi] of an agent-frame point; zeros when there is none.
fn encode_point(p: Option<Vec2>) -> [f32; 3] {
    p.map_or([0.0; 3], |p| {
        [
            1.0,
            p.length().min(MAX_RANGE_M) / RANGE_SCALE_M,
            p.y.atan2(p.x) / std::f32::consts::PI,
        ]
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_are_encoded_as_range_and_bearing() {
        let [a, b, c] = encode_point(Some(Vec2::new(1.0, 1.0)));
        assert_eq!(a, 1.0);
        assert!((b - 2f32.sqrt() / 2.0).abs() < 1e-6);
        assert!((c - 0.25).abs() < 1e-6);
        assert_eq!(encode_point(Some(Vec2::new(0.0, -9.0)))[1..], [2.0, -0.5]);
        assert_eq!(encode_point(None), [0.0; 3]);
    }
}

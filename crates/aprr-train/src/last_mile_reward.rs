//! The last mile's reward (paper Eq. 7-9, TASK.md section 7):
//! `R = slack + w_d * delta d_obj + w_p * (sign dMaskIoU + sign dBoxIoU + sign dConf) + R_stop`,
//! `R_stop = stop_reward` for a STOP within `stop_distance_m` of a viewpoint with
//! `|theta - theta_v| < stop_angle_deg`, else `stop_penalty`. The IoUs compare the detector's
//! target mask and box with the ground-truth target's in the same frame; the confidence is the
//! detector's best for the target. Ground truth reaches only this reward.

use crate::last_mile_task::LastMileTaskConfig;
use aprr_perception::{Detections, GoalRole, Vocabulary, box_iou, mask_bbox, mask_iou};

/// How well the detector sees the target in one frame.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PerceptionScore {
    /// IoU of the union of the target detections' masks with the ground-truth target mask.
    pub mask_iou: f32,
    /// IoU of their boxes (0 when either is empty).
    pub box_iou: f32,
    /// The best target confidence (0 when nothing is detected).
    pub confidence: f32,
}

/// The score of `detections` against the ground-truth target mask `truth` (sorted pixel
/// indices of a `width`-wide frame).
pub fn perception_score(
    detections: &Detections,
    vocabulary: &Vocabulary,
    truth: &[u32],
) -> PerceptionScore {
    let targets: Vec<_> = detections
        .items
        .iter()
        .filter(|d| vocabulary.role(d.category) == Some(GoalRole::Object))
        .collect();
    let mut mask: Vec<u32> = targets
        .iter()
        .flat_map(|d| d.mask.iter().copied())
        .collect();
    mask.sort_unstable();
    mask.dedup();
    let width = detections.width;
    let boxes = (width > 0).then(|| (mask_bbox(&mask, width), mask_bbox(truth, width)));
    let box_iou = match boxes {
        Some((Some(a), Some(b))) => box_iou(a, b),
        _ => 0.0,
    };
    PerceptionScore {
        mask_iou: mask_iou(&mask, truth),
        box_iou,
        confidence: targets.iter().map(|d| d.confidence).fold(0.0, f32::max),
    }
}

/// Where a STOP ends: distance to the nearest viewpoint (m) and |theta - theta_v| (rad).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StopPlace {
    /// Euclidean distance to the nearest viewpoint (m).
    pub distance_m: f32,
    /// |yaw - theta_v| of that viewpoint (rad).
    pub yaw_error: f32,
}

/// Whether a STOP at `place` earns `stop_reward` (Eq. 9).
pub fn stop_succeeds(config: &LastMileTaskConfig, place: StopPlace) -> bool {
    place.distance_m < config.stop_distance_m
        && place.yaw_error < config.stop_angle_deg.to_radians()
}

/// One step's reward: the geodesic distance to the nearest viewpoint before and after, the
/// perception scores before and after, and the STOP's place when the action was STOP.
pub fn step_reward(
    config: &LastMileTaskConfig,
    distance: (f32, f32),
    score: (PerceptionScore, PerceptionScore),
    stop: Option<StopPlace>,
) -> f32 {
    let (a, b) = score;
    let signs = sign(b.mask_iou - a.mask_iou)
        + sign(b.box_iou - a.box_iou)
        + sign(b.confidence - a.confidence);
    let moved = distance.0 - distance.1;
    let moved = if moved.is_finite() { moved } else { 0.0 };
    let r_stop = match stop {
        None => 0.0,
        Some(p) if stop_succeeds(config, p) => config.stop_reward,
        Some(_) => config.stop_penalty,
    };
    config.slack_reward + config.distance_weight * moved + config.perception_weight * signs + r_stop
}

/// -1, 0 or 1; changes smaller than 1e-6 count as none.
fn sign(x: f32) -> f32 {
    if x > 1e-6 {
        1.0
    } else if x < -1e-6 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_perception::{Category, Detection};
    use aprr_types::{Goal, ObjectCategory, ReceptacleCategory};

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 1e-6
    }

    /// Hand-computed: -0.005 + 0.5 * 0.25 + 0.2 * (1 + 1 - 1) = 0.32 for a step 0.25 m closer
    /// whose masks and boxes improved while the confidence fell; a good STOP adds 10, a bad
    /// one -5; nothing changed costs the slack alone.
    #[test]
    fn the_reward_is_eq_7_to_9() {
        let c = LastMileTaskConfig::default();
        let before = PerceptionScore {
            mask_iou: 0.2,
            box_iou: 0.3,
            confidence: 0.7,
        };
        let after = PerceptionScore {
            mask_iou: 0.5,
            box_iou: 0.6,
            confidence: 0.6,
        };
        let r = step_reward(&c, (1.0, 0.75), (before, after), None);
        assert!(close(r, 0.32), "{r}");
        let good = StopPlace {
            distance_m: 0.05,
            yaw_error: 10f32.to_radians(),
        };
        let r = step_reward(&c, (0.05, 0.05), (after, after), Some(good));
        assert!(close(r, 9.995), "{r}");
        let turned_away = StopPlace {
            yaw_error: 16f32.to_radians(),
            ..good
        };
        let r = step_reward(&c, (0.05, 0.05), (after, after), Some(turned_away));
        assert!(close(r, -5.005), "{r}");
        let far = StopPlace {
            distance_m: 0.1,
            ..good
        };
        assert!(!stop_succeeds(&c, far), "0.1 m is not within 0.1 m");
        let r = step_reward(&c, (2.0, 2.25), (after, before), None);
        assert!(close(r, -0.005 - 0.125 + 0.2 * (-1.0 - 1.0 + 1.0)), "{r}");
        assert!(close(
            step_reward(&c, (1.0, 1.0), (before, before), None),
            -0.005
        ));
    }

    /// Hand-computed IoUs on a 4-wide frame: detected pixels {1, 2, 5} (two target detections,
    /// one overlapping) against the truth {2, 5, 6}: mask IoU 2/4; boxes columns 1-2 rows 0-1
    /// against columns 1-2 rows 0-1 (the truth's box is also 1..2 x 0..1): box IoU 1.
    #[test]
    fn perception_scores_compare_with_the_ground_truth() {
        let goal = Goal {
            object: ObjectCategory::from_name("cup").unwrap(),
            start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
            goal_receptacle: ReceptacleCategory::from_name("sink").unwrap(),
        };
        let vocabulary = Vocabulary::for_goal(goal);
        let det = |category, confidence, mask: Vec<u32>| Detection {
            category,
            confidence,
            bbox: [0, 0, 0, 0],
            mask,
        };
        let cup = Category::Object(goal.object);
        let table = Category::Receptacle(goal.start_receptacle);
        let detections = Detections {
            height: 3,
            width: 4,
            items: vec![
                det(cup, 0.4, vec![1, 2]),
                det(cup, 0.7, vec![2, 5]),
                det(table, 0.9, vec![0, 1, 2, 3]),
            ],
        };
        let s = perception_score(&detections, &vocabulary, &[2, 5, 6]);
        assert!(close(s.mask_iou, 0.5), "{s:?}");
        assert!(close(s.box_iou, 1.0), "{s:?}");
        assert!(close(s.confidence, 0.7), "{s:?}");
        let none = perception_score(&Detections::default(), &vocabulary, &[2, 5]);
        assert_eq!(none, PerceptionScore::default());
    }
}

//! The last mile's reward (Eq. 7-9) on a hand-built room: a step that brings the target into view
//! raises the mask IoU, the box IoU and the confidence; a step back lowers the confidence; a STOP
//! at a viewpoint facing the cup earns +10, turned 20 deg away or across the room -5.

use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{Env, Episode, SimConfig, cup_room};
use aprr_sim_perception::{GtDetector, SimDetector, SimDetectorConfig, SimFrame, SimPerception};
use aprr_train::{
    LastMileTaskConfig, PerceptionScore, StopPlace, perception_score, step_reward, stop_succeeds,
};
use aprr_types::Pose2;

fn room() -> (Env, Episode) {
    let (library, episode) = cup_room(&SimConfig::default()).unwrap();
    let mut env = Env::new(library);
    env.reset(&episode).unwrap();
    (env, episode)
}

/// The score of `detector` at `pose`, and the geodesic distance to the nearest viewpoint there.
fn at(env: &mut Env, detector: &mut dyn SimPerception, pose: Pose2) -> (PerceptionScore, f32) {
    env.place(pose).unwrap();
    let goal = env.episode().unwrap().goal;
    let vocabulary = Vocabulary::for_goal(goal);
    let mut detections = Detections::default();
    detector
        .detect(&SimFrame::of(env).unwrap(), &vocabulary, &mut detections)
        .unwrap();
    let gt = env.ground_truth().unwrap();
    let truth: Vec<u32> = (0..gt.instances.data.len() as u32)
        .filter(|&i| gt.candidates.contains(&gt.instances.data[i as usize]))
        .collect();
    let p = env.privileged().unwrap();
    (
        perception_score(&detections, &vocabulary, &truth),
        p.geodesic_to_viewpoint,
    )
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() < 1e-5
}

#[test]
fn turning_the_target_into_view_raises_all_three_terms() {
    let (mut env, _) = room();
    let c = LastMileTaskConfig::default();
    let mut gt = GtDetector::new();
    // 1.5 m left of the cup, facing away from it, then facing it (the same place: d unchanged).
    let away = at(
        &mut env,
        &mut gt,
        Pose2::new(5.25, 2.75, std::f32::consts::PI),
    );
    let facing = at(&mut env, &mut gt, Pose2::new(5.25, 2.75, 0.0));
    assert_eq!(
        away.0,
        PerceptionScore::default(),
        "nothing seen facing away"
    );
    assert!(facing.0.mask_iou > 0.99 && facing.0.box_iou > 0.99 && facing.0.confidence > 0.99);
    let r = step_reward(&c, (away.1, facing.1), (away.0, facing.0), None);
    assert!(close(r, -0.005 + 0.2 * 3.0), "{r}");
}

#[test]
fn a_step_back_lowers_the_confidence() {
    let (mut env, _) = room();
    let c = LastMileTaskConfig::default();
    let config = SimDetectorConfig {
        view_noise: 0.0,
        frame_noise: 0.0,
        false_positives_per_frame: 0.0,
        background_spots_per_receptacle: 0.0,
        confusion_rate: 0.0,
        ..SimDetectorConfig::default()
    };
    let mut detector = SimDetector::new(config, 7).unwrap();
    let near = at(&mut env, &mut detector, Pose2::new(5.5, 2.75, 0.0));
    let back = at(&mut env, &mut detector, Pose2::new(5.25, 2.75, 0.0));
    assert!(near.0.confidence > back.0.confidence, "{near:?} {back:?}");
    let moved = near.1 - back.1;
    assert!(moved < 0.0, "the step back is farther from the viewpoints");
    let signs = [
        back.0.mask_iou - near.0.mask_iou,
        back.0.box_iou - near.0.box_iou,
        -1.0,
    ]
    .map(|d: f32| {
        if d > 1e-6 {
            1.0
        } else if d < -1e-6 {
            -1.0
        } else {
            0.0
        }
    });
    let expected = -0.005 + 0.5 * moved + 0.2 * signs.iter().sum::<f32>();
    let r = step_reward(&c, (near.1, back.1), (near.0, back.0), None);
    assert!(close(r, expected), "{r} vs {expected}");
}

#[test]
fn a_stop_is_rewarded_only_at_a_viewpoint_facing_the_cup() {
    let (mut env, _) = room();
    let c = LastMileTaskConfig::default();
    let v = env.geometry().unwrap().viewpoints[0].viewpoint;
    let stop_at = |env: &mut Env, pose: Pose2| {
        env.place(pose).unwrap();
        let p = env.privileged().unwrap();
        let place = StopPlace {
            distance_m: p.euclidean_to_viewpoint,
            yaw_error: p.viewpoint_yaw_error,
        };
        let s = PerceptionScore::default();
        (
            stop_succeeds(&c, place),
            step_reward(&c, (1.0, 1.0), (s, s), Some(place)),
        )
    };
    let good = stop_at(&mut env, Pose2::new(v.position.x, v.position.y, v.yaw));
    assert!(good.0 && close(good.1, 9.995), "{good:?}");
    let turned = stop_at(
        &mut env,
        Pose2::new(v.position.x, v.position.y, v.yaw + 0.35),
    );
    assert!(!turned.0 && close(turned.1, -5.005), "{turned:?}");
    let off = stop_at(&mut env, Pose2::new(2.0, 2.0, v.yaw));
    assert!(!off.0 && close(off.1, -5.005), "{off:?}");
}

//! The last mile's range inputs (`target_range.rs`) on the hand-built cup room: the range and
//! bearing read from the depth under the ground-truth mask agree with the simulator's distance
//! to the cup's centre, and the map's nearest cup cell agrees with both once the map has seen it.

use aprr_map::{MapConfig, SemanticMap};
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{Env, SimConfig, cup_room};
use aprr_sim_perception::{GtDetector, SimFrame, SimPerception};
use aprr_types::Pose2;

/// The range inputs at `pose` (the map updated with this one frame), and the simulator's
/// floor-plane distance from there to the cup's centre.
fn inputs_at(pose: Pose2) -> ([f32; aprr_policy::RANGE_INPUTS], f32) {
    let (library, episode) = cup_room(&SimConfig::default()).unwrap();
    let mut env = Env::new(library);
    env.reset(&episode).unwrap();
    env.place(pose).unwrap();
    let goal = episode.goal;
    let vocabulary = Vocabulary::for_goal(goal);
    let mut detections = Detections::default();
    GtDetector::new()
        .detect(&SimFrame::of(&env).unwrap(), &vocabulary, &mut detections)
        .unwrap();
    let obs = env.observation().unwrap();
    let mut map = SemanticMap::new(MapConfig::default()).unwrap();
    map.update(obs, &detections, &vocabulary, None).unwrap();
    let inputs = aprr_policy::range_inputs(obs, &detections, &vocabulary, Some(&map));
    (inputs, env.privileged().unwrap().distance_to_candidate)
}

#[test]
fn the_frame_and_the_map_give_the_cups_range_and_bearing() {
    // Facing the cup at (6.75, 2.75) from 1.1-2.0 m, straight on and 10 deg off to the right.
    for (x, yaw_deg) in [(5.65, 0.0f32), (5.25, 0.0), (4.75, 10.0)] {
        let (v, truth) = inputs_at(Pose2::new(x, 2.75, yaw_deg.to_radians()));
        assert_eq!(
            (v[0], v[3]),
            (1.0, 1.0),
            "seen in the frame and on the map: {v:?}"
        );
        for (range, bearing) in [(v[1] * 2.0, v[2] * 180.0), (v[4] * 2.0, v[5] * 180.0)] {
            assert!(
                (range - truth).abs() < 0.1,
                "range {range} against {truth} at x {x}"
            );
            assert!(
                (bearing + yaw_deg).abs() < 5.0,
                "bearing {bearing} deg at yaw {yaw_deg}"
            );
        }
    }
}

#[test]
fn facing_away_the_frame_shows_nothing() {
    let (v, _) = inputs_at(Pose2::new(5.5, 2.75, std::f32::consts::PI));
    assert_eq!(v, [0.0; aprr_policy::RANGE_INPUTS]);
}

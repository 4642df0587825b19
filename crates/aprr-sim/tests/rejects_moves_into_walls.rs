//! The OVMM motion model: a forward move that would collide is rejected whole and counted; turns
//! never collide; each action counts as a step.

use aprr_sim::{Env, Episode, HomeLibrary, SimConfig, home_from_ascii};
use aprr_types::{
    Action, EpisodeId, Goal, HomeIndex, ObjectCategory, Pose2, ReceptacleCategory, Split,
};
use std::sync::Arc;

/// 0.5 m cells: a 4.5 m x 2.5 m room with a table and a cup near its left end.
const PLAN: &str = "
###########
#.........#
#.To......#
#.........#
#.........#
#.........#
###########
";

fn setup() -> (Env, Arc<aprr_sim::Home>, Episode) {
    let config = SimConfig::default();
    let home = Arc::new(home_from_ascii(PLAN, 0.5, &config).unwrap());
    let env = Env::new(Arc::new(HomeLibrary::new(config)));
    let goal = Goal {
        object: ObjectCategory::from_name("cup").unwrap(),
        start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
        goal_receptacle: ReceptacleCategory::from_name("shelves").unwrap(),
    };
    // Facing +x along the row y = 1.25 m; the right wall's face is at x = 5.0 m.
    let episode = Episode {
        id: EpisodeId(0),
        split: Split::Train,
        home: HomeIndex(0),
        start: Pose2::new(3.5, 1.25, 0.0),
        goal,
    };
    (env, home, episode)
}

#[test]
fn forward_into_a_wall_is_rejected_and_counted() {
    let (mut env, home, episode) = setup();
    env.reset_in(home, &episode).unwrap();
    let mut last = episode.start;
    let mut collisions = 0;
    for step in 1..=10 {
        let r = env.step(Action::MoveForward).unwrap();
        let p = r.privileged;
        assert_eq!(p.steps, step);
        if p.collided {
            collisions += 1;
            assert_eq!(
                p.pose, last,
                "a rejected move leaves the agent where it was"
            );
        } else {
            assert!(
                (p.pose.x - last.x - 0.25).abs() < 1e-5,
                "a free move advances 0.25 m"
            );
        }
        assert_eq!(p.collisions, collisions);
        last = p.pose;
    }
    assert!(
        collisions >= 5,
        "the wall stops the agent: {collisions} collisions"
    );
    // The agent stops short of the wall by at least its radius.
    assert!(last.x <= 5.0 - 0.3 + 1e-4 && last.x > 4.0, "x = {}", last.x);
}

#[test]
fn turns_never_collide_even_against_a_wall() {
    let (mut env, home, episode) = setup();
    env.reset_in(home, &episode).unwrap();
    for _ in 0..8 {
        env.step(Action::MoveForward).unwrap();
    }
    let before = env.privileged().unwrap();
    for k in 0..24 {
        let action = if k % 3 == 0 {
            Action::TurnRight
        } else {
            Action::TurnLeft
        };
        let p = env.step(action).unwrap().privileged;
        assert!(!p.collided);
        assert_eq!(p.collisions, before.collisions);
        assert_eq!((p.pose.x, p.pose.y), (before.pose.x, before.pose.y));
    }
}

#[test]
fn stop_ends_the_episode_and_further_steps_are_errors() {
    let (mut env, home, episode) = setup();
    assert!(env.step(Action::Stop).is_err(), "step before reset");
    env.reset_in(home, &episode).unwrap();
    let r = env.step(Action::Stop).unwrap();
    assert!(r.done);
    assert_eq!(r.privileged.end, Some(aprr_sim::EndReason::Stop));
    assert!(env.step(Action::MoveForward).is_err());
}

#[test]
fn the_step_limit_ends_the_episode() {
    let (_, home, episode) = setup();
    let mut config = SimConfig::default();
    config.episode.max_steps = 5;
    let mut env = Env::new(Arc::new(HomeLibrary::new(config)));
    env.reset_in(home, &episode).unwrap();
    for k in 1..=5 {
        let r = env.step(Action::TurnLeft).unwrap();
        assert_eq!(r.done, k == 5);
    }
    assert_eq!(
        env.privileged().unwrap().end,
        Some(aprr_sim::EndReason::MaxSteps)
    );
}

#[test]
fn privileged_distances_point_at_the_candidate_and_its_viewpoints() {
    let (mut env, home, episode) = setup();
    let cup = home.objects[0].center.truncate();
    env.reset_in(home, &episode).unwrap();
    let p = env.privileged().unwrap();
    let start = glam::Vec2::new(episode.start.x, episode.start.y);
    assert!(
        (p.distance_to_candidate - (cup - start).length()).abs() < 1e-5,
        "DTG is to the cup's centre"
    );
    let nearest = env.geometry().unwrap().nearest_viewpoint(start).unwrap().0;
    assert!((p.euclidean_to_viewpoint - nearest).abs() < 1e-6);
    assert!(
        p.geodesic_to_viewpoint >= nearest - 0.05,
        "geodesic is never much shorter than straight"
    );
}

//! APRR's Rule Model stays in step with what was executed when the policy overrules it: told the
//! executed action (`Agent::executed`), Rule* marks the collision of a forward move it did not
//! choose; left untold, it believes its own choice (the panorama's turns) and marks nothing.

mod common;

use aprr_agent::{Agent, Percept, RuleAgent, RuleConfig};
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{Env, Episode, HomeLibrary, SimConfig, home_from_ascii};
use aprr_sim_perception::{GtDetector, SimFrame, SimPerception};
use aprr_types::{Action, EpisodeId, HomeIndex, Pose2, Split};
use common::{ROOM, goal};
use std::sync::Arc;

#[test]
fn a_rule_model_told_the_executed_moves_marks_their_collisions() {
    let config = SimConfig::default();
    let home = Arc::new(home_from_ascii(ROOM, 0.5, &config).unwrap());
    let episode = Episode {
        id: EpisodeId(0),
        split: Split::Train,
        home: HomeIndex(0),
        // Facing the left wall, 0.75 m from it.
        start: Pose2::new(1.25, 2.25, std::f32::consts::PI),
        goal: goal(),
    };
    let mut env = Env::new(Arc::new(HomeLibrary::new(config)));
    env.reset_in(home, &episode).unwrap();
    let mut told = RuleAgent::new(RuleConfig::default()).unwrap();
    let mut untold = RuleAgent::new(RuleConfig::default()).unwrap();
    told.reset(episode.goal);
    untold.reset(episode.goal);
    let mut detector = GtDetector::new();
    let vocabulary = Vocabulary::for_goal(episode.goal);
    let mut detections = Detections::default();
    let mut overruled = 0;
    for _ in 0..10 {
        let frame = SimFrame::of(&env).unwrap();
        detector
            .detect(&frame, &vocabulary, &mut detections)
            .unwrap();
        let percept = Percept {
            observation: env.observation().unwrap(),
            detections: &detections,
        };
        // The policy drives forward whatever the rules say (they start with a panorama).
        let choice = told.act(&percept);
        untold.act(&percept);
        overruled += usize::from(choice != Action::MoveForward);
        told.executed(Action::MoveForward);
        env.step(Action::MoveForward).unwrap();
    }
    let collisions = env.privileged().unwrap().collisions;
    assert!(
        overruled >= 8,
        "the rules wanted to turn: {overruled} of 10 overruled"
    );
    assert!(collisions > 0, "the walk hits the wall");
    // One more percept lets both process the last step's result.
    let frame = SimFrame::of(&env).unwrap();
    detector
        .detect(&frame, &vocabulary, &mut detections)
        .unwrap();
    let percept = Percept {
        observation: env.observation().unwrap(),
        detections: &detections,
    };
    told.act(&percept);
    untold.act(&percept);
    assert!(
        told.map().has_collisions(),
        "told, it marks the blocked cells ahead"
    );
    assert!(
        !untold.map().has_collisions(),
        "untold, it believes it only turned"
    );
    // Both maps place the agent where the simulator has it (from GPS and compass).
    let p = told.map().pose();
    let q = untold.map().pose();
    assert!((p.x - q.x).abs() < 1e-6 && (p.y - q.y).abs() < 1e-6);
}

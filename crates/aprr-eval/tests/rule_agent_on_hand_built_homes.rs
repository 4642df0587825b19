//! Rule* on hand-built homes: it finds a visible target and stops at a viewpoint; when the target
//! cannot be reached it gives up with a clear end reason instead of looping to the step limit.

mod common;

use aprr_agent::{Agent, Percept, RuleAgent, RuleConfig};
use aprr_eval::run_episode;
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{EndReason, Env, Episode, HomeLibrary, SimConfig, home_from_ascii};
use aprr_sim_perception::{GtDetector, SimFrame, SimPerception};
use aprr_types::{EpisodeId, HomeIndex, Pose2, Split};
use common::{ROOM, goal};
use std::sync::Arc;

#[test]
fn finds_a_visible_target_and_stops_at_a_viewpoint() {
    let config = SimConfig::default();
    let library = Arc::new(HomeLibrary::new(config.clone()));
    library
        .insert(
            Split::Train,
            0,
            home_from_ascii(ROOM, 0.5, &config).unwrap(),
        )
        .unwrap();
    let episode = Episode {
        id: EpisodeId(0),
        split: Split::Train,
        home: HomeIndex(0),
        start: Pose2::new(1.25, 2.25, 0.0),
        goal: goal(),
    };
    let mut env = Env::new(library);
    let mut agent = RuleAgent::new(RuleConfig::default()).unwrap();
    let (result, trajectory) =
        run_episode(&mut env, &mut GtDetector::new(), &mut agent, &episode, 0).unwrap();
    assert!(result.metrics.success, "{result:?}");
    assert_eq!(result.end_reason, "stop:stopped_at_target");
    assert!(result.steps < 200, "{} steps", result.steps);
    // It stopped at the first success state or after it.
    assert!(
        result
            .first_stoppable_step
            .is_some_and(|s| s <= result.steps),
        "{result:?}"
    );
    assert!(
        result.metrics.pic > 0.001 && result.metrics.spl > 0.0 && result.metrics.dtg < 1.2,
        "{result:?}"
    );
    assert_eq!(trajectory.poses.len() as u32, result.steps + 1);
}

/// Two rooms with no door: the agent starts in the small one, the cup is in the large one.
const SEALED: &str = "
####################
#......#...........#
#......#...........#
#......#...........#
#......#........To.#
#......#........TT.#
#......#...........#
####################
";

#[test]
fn an_unreachable_target_ends_with_a_reason_before_the_step_limit() {
    let config = SimConfig::default();
    let home = Arc::new(home_from_ascii(SEALED, 0.5, &config).unwrap());
    let library = Arc::new(HomeLibrary::new(config));
    let episode = Episode {
        id: EpisodeId(0),
        split: Split::Train,
        home: HomeIndex(0),
        start: Pose2::new(1.75, 2.0, 0.0),
        goal: goal(),
    };
    let mut env = Env::new(library);
    env.reset_in(home, &episode).unwrap();
    let mut agent = RuleAgent::new(RuleConfig::default()).unwrap();
    agent.reset(episode.goal);
    let (mut detector, vocab, mut dets) = (
        GtDetector::new(),
        Vocabulary::for_goal(episode.goal),
        Detections::default(),
    );
    let mut last = None;
    for _ in 0..800 {
        let action = {
            let obs = env.observation().unwrap();
            let frame = SimFrame::of(&env).unwrap();
            detector.detect(&frame, &vocab, &mut dets).unwrap();
            agent.act(&Percept {
                observation: obs,
                detections: &dets,
            })
        };
        let r = env.step(action).unwrap();
        last = Some(r.privileged);
        if r.done {
            break;
        }
    }
    let last = last.unwrap();
    assert_eq!(
        last.end,
        Some(EndReason::Stop),
        "the agent gave up by itself"
    );
    assert!(last.steps < 400, "it took {} steps", last.steps);
    assert!(!last.success_if_stopped);
    assert!(
        agent
            .stop_reason()
            .is_some_and(|r| r.contains("nothing_left") || r.contains("failing")),
        "{:?}",
        agent.stop_reason()
    );
}

//! Rule*'s decision logic on hand-built homes (TASK.md section 6): the panorama, the goal priority
//! (object on a start receptacle > start receptacles not yet been close to > frontier), the
//! fall-back to the target seen anywhere, the stop rule (in the goal region, facing the object),
//! and stuck and loop detection with the blacklist of failing goals.

mod common;

use aprr_agent::{Agent, Percept, RuleAgent, RuleConfig};
use aprr_perception::{Category, Detections, Vocabulary};
use aprr_sim::{Env, Episode, HomeLibrary, SimConfig, home_from_ascii};
use aprr_sim_perception::{GtDetector, SimFrame, SimPerception};
use aprr_types::{Action, EpisodeId, HomeIndex, Pose2, Split};
use common::{ROOM, goal};
use std::sync::Arc;

/// A table without a cup in the first room, a door to a second room with a cup on a table.
const TWO_ROOMS: &str = "
########################
#.......#..............#
#.......#..............#
#.......#...........To.#
#.TT....#...........TT.#
#.TT...................#
#.......#..............#
#.......#..............#
########################
";

/// One step of a drive: what the agent did and why.
#[derive(Debug)]
struct Step {
    action: Action,
    target: Option<&'static str>,
    pose: Pose2,
}

/// How the robot is driven.
#[derive(Clone, Copy, Default)]
struct Drive {
    /// The simulator is never stepped: the robot's wheels slip, so every observation is the
    /// first one (the pose never changes).
    frozen: bool,
    /// The detector never reports the start receptacle (a receptacle it fails to recognise).
    blind_to_receptacle: bool,
}

/// Drives `agent` for up to `steps` steps from `start` in `plan` towards a cup on a table, or
/// until it STOPs.
fn drive(plan: &str, start: Pose2, agent: &mut RuleAgent, steps: usize, how: Drive) -> Vec<Step> {
    let goal = goal();
    let config = SimConfig::default();
    let home = Arc::new(home_from_ascii(plan, 0.5, &config).unwrap());
    let mut env = Env::new(Arc::new(HomeLibrary::new(config)));
    let episode = Episode {
        id: EpisodeId(0),
        split: Split::Train,
        home: HomeIndex(0),
        start,
        goal,
    };
    env.reset_in(home, &episode).unwrap();
    agent.reset(goal);
    let (mut detector, vocab, mut dets) = (
        GtDetector::new(),
        Vocabulary::for_goal(goal),
        Detections::default(),
    );
    let mut out = Vec::new();
    for _ in 0..steps {
        let frame = SimFrame::of(&env).unwrap();
        detector.detect(&frame, &vocab, &mut dets).unwrap();
        if how.blind_to_receptacle {
            let table = Category::Receptacle(goal.start_receptacle);
            dets.items.retain(|d| d.category != table);
        }
        let action = agent.act(&Percept {
            observation: env.observation().unwrap(),
            detections: &dets,
        });
        let pose = env.privileged().unwrap().pose;
        out.push(Step {
            action,
            target: agent.debug().0,
            pose,
        });
        if action == Action::Stop {
            break;
        }
        if !how.frozen {
            env.step(action).unwrap();
        }
    }
    out
}

/// The first target the agent heads for after its panorama.
fn first_target(steps: &[Step], config: &RuleConfig) -> Option<&'static str> {
    steps.get(config.panorama_turns as usize)?.target
}

#[test]
fn the_panorama_comes_first_then_the_object_on_a_start_receptacle() {
    let config = RuleConfig::default();
    let mut agent = RuleAgent::new(config.clone()).unwrap();
    // 2.5 m from the cup: the panorama maps it (depth beyond 3.5 m is ignored).
    let steps = drive(
        ROOM,
        Pose2::new(4.25, 2.25, 0.0),
        &mut agent,
        60,
        Drive::default(),
    );
    let panorama = config.panorama_turns as usize;
    assert!(
        steps[..panorama]
            .iter()
            .all(|s| s.action == Action::TurnLeft)
    );
    assert!(steps[..panorama].iter().all(|s| s.target.is_none()));
    assert_eq!(first_target(&steps, &config), Some("object"));
}

#[test]
fn an_unvisited_start_receptacle_comes_before_the_frontier() {
    let start = Pose2::new(2.25, 1.25, 0.0);
    let config = RuleConfig::default();
    let mut agent = RuleAgent::new(config.clone()).unwrap();
    let steps = drive(TWO_ROOMS, start, &mut agent, 30, Drive::default());
    assert_eq!(first_target(&steps, &config), Some("receptacle"));
    // Without receptacle visits (FBE's setting) the same view sends it to the frontier.
    let no_visits = RuleConfig {
        visit_receptacles: false,
        ..RuleConfig::default()
    };
    let mut agent = RuleAgent::new(no_visits.clone()).unwrap();
    let steps = drive(TWO_ROOMS, start, &mut agent, 30, Drive::default());
    assert_eq!(first_target(&steps, &no_visits), Some("frontier"));
}

#[test]
fn the_stop_rule_stops_in_the_goal_region_facing_the_object() {
    let mut agent = RuleAgent::new(RuleConfig::default()).unwrap();
    let steps = drive(
        ROOM,
        Pose2::new(1.25, 2.25, 0.0),
        &mut agent,
        400,
        Drive::default(),
    );
    let last = steps.last().unwrap();
    assert_eq!(last.action, Action::Stop);
    assert_eq!(agent.stop_reason(), Some("stopped_at_target"));
    // The cup stands at the centre of ROOM's `o` cell: (6.75, 2.75).
    let (dx, dy) = (6.75 - last.pose.x, 2.75 - last.pose.y);
    let distance = (dx * dx + dy * dy).sqrt();
    let mut error = dy.atan2(dx) - last.pose.yaw;
    error = (error + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI;
    // Inside the 0.5 m goal region around the object's map cells (the table's edge is 0.25 m
    // from the cup), facing it within the rule's 20 deg plus the map's cell quantisation.
    assert!(distance < 1.0, "stopped {distance} m from the cup");
    assert!(
        error.abs().to_degrees() < 25.0,
        "facing {} deg off",
        error.to_degrees()
    );
    // It never stopped before: only the last action is a STOP.
    assert!(
        steps[..steps.len() - 1]
            .iter()
            .all(|s| s.action != Action::Stop)
    );
}

#[test]
fn with_everything_explored_it_falls_back_to_the_target_seen_anywhere() {
    // The detector never recognises the table, so the cup is never seen on a start receptacle.
    let start = Pose2::new(1.25, 2.25, 0.0);
    let blind = Drive {
        blind_to_receptacle: true,
        ..Drive::default()
    };
    let mut agent = RuleAgent::new(RuleConfig::default()).unwrap();
    let steps = drive(ROOM, start, &mut agent, 800, blind);
    assert!(
        steps.iter().any(|s| s.target == Some("frontier")),
        "it explores first"
    );
    assert_eq!(agent.stop_reason(), Some("stopped_at_target"));
    assert_eq!(steps.last().unwrap().target, Some("object"));
    let no_fall_back = RuleConfig {
        fall_back_to_any_object: false,
        ..RuleConfig::default()
    };
    let mut agent = RuleAgent::new(no_fall_back).unwrap();
    drive(ROOM, start, &mut agent, 800, blind);
    assert_eq!(agent.stop_reason(), Some("nothing_left_to_explore"));
}

/// Runs a robot that cannot move (its wheels slip: the pose never changes) on TWO_ROOMS with
/// `config`, and returns the steps and the stop reason.
fn slipping(config: RuleConfig, steps: usize) -> (Vec<Step>, Option<&'static str>) {
    let mut agent = RuleAgent::new(config).unwrap();
    let frozen = Drive {
        frozen: true,
        ..Drive::default()
    };
    let out = drive(
        TWO_ROOMS,
        Pose2::new(2.25, 1.25, 0.0),
        &mut agent,
        steps,
        frozen,
    );
    (out, agent.stop_reason())
}

#[test]
fn a_robot_that_cannot_move_is_found_stuck_and_its_goals_are_blacklisted() {
    // Stuck detection alone (no loop detection): the goals fail one after the other and are
    // blacklisted until none is left.
    let stuck_only = RuleConfig {
        loop_visits: u16::MAX,
        ..RuleConfig::default()
    };
    let (steps, reason) = slipping(stuck_only.clone(), 800);
    assert_eq!(steps.last().unwrap().action, Action::Stop, "{reason:?}");
    assert!(
        matches!(
            reason,
            Some("all_goals_failing" | "nothing_left_to_explore")
        ),
        "{reason:?}"
    );
    // Without the blacklist the same robot never gives up.
    let (steps, reason) = slipping(
        RuleConfig {
            blacklist_failing_goals: false,
            ..stuck_only
        },
        800,
    );
    assert!(steps.iter().all(|s| s.action != Action::Stop), "{reason:?}");
}

#[test]
fn a_robot_that_keeps_to_one_cell_is_found_looping() {
    // Loop detection alone (the stuck window longer than the episode): one cell visited more
    // than `loop_visits` times fails the goal; with a lower bound it fails sooner.
    let loop_only = |loop_visits: u16| RuleConfig {
        stuck_window: 10_000,
        loop_visits,
        ..RuleConfig::default()
    };
    let (steps, reason) = slipping(loop_only(24), 800);
    assert_eq!(steps.last().unwrap().action, Action::Stop, "{reason:?}");
    let (fewer, _) = slipping(loop_only(6), 800);
    assert!(
        fewer.len() < steps.len(),
        "{} vs {}",
        fewer.len(),
        steps.len()
    );
}

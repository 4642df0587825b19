//! The hand-over to the last mile (issue: the last-mile policy): at the exploration agent's STOP
//! the last-mile agent takes over the same episode with the exploration agent's map, the step
//! count carries on, the simulator turns by the last mile's angle, the episode's limit holds, and
//! the exploration STOP is recorded; without a last mile nothing changes.

use aprr_agent::{
    Agent, GreedyConfig, GreedyLastMile, HandOver, LastMile, LastMileConfig, Percept, RuleAgent,
    RuleConfig,
};
use aprr_eval::{LastMileRun, run_episode, run_episode_observed};
use aprr_map::SemanticMap;
use aprr_sim::{Env, Episode, SimConfig, cup_room};
use aprr_sim_perception::GtDetector;
use aprr_types::{Action, Goal};

/// A last mile that records what it was given, turns left `turns` times, then stops.
#[derive(Default)]
struct Probe {
    took_over: Option<(bool, f32)>,
    first_step: Option<u32>,
    yaws: Vec<f32>,
    turns: u32,
    acted: u32,
}

impl Agent for Probe {
    fn reset(&mut self, _goal: Goal) {}
    fn act(&mut self, p: &Percept<'_>) -> Action {
        self.first_step.get_or_insert(p.observation.step);
        self.yaws.push(p.observation.compass);
        self.acted += 1;
        if self.acted <= self.turns {
            Action::TurnLeft
        } else {
            Action::Stop
        }
    }
    fn stop_reason(&self) -> Option<&'static str> {
        Some("probe")
    }
}

impl LastMile for Probe {
    fn take_over(&mut self, map: Option<&SemanticMap>, turn_deg: f32) {
        self.took_over = Some((map.is_some(), turn_deg));
    }
}

fn room(max_steps: u32) -> (Env, Episode) {
    let mut config = SimConfig::default();
    config.episode.max_steps = max_steps;
    let (library, episode) = cup_room(&config).unwrap();
    (Env::new(library), episode)
}

#[test]
fn the_last_mile_takes_over_at_the_exploration_stop() {
    let (mut env, episode) = room(800);
    let mut explorer = RuleAgent::new(RuleConfig::default()).unwrap();
    let (alone, _) =
        run_episode(&mut env, &mut GtDetector::new(), &mut explorer, &episode, 0).unwrap();
    assert_eq!(alone.end_reason, "stop:stopped_at_target");
    assert!(alone.exploration_stop.is_none());
    let mut probe = Probe {
        turns: 2,
        ..Default::default()
    };
    let config = LastMileConfig {
        turn_deg: 15.0,
        max_steps: 100,
        ..LastMileConfig::default()
    };
    let run = Some(LastMileRun {
        agent: &mut probe,
        config: &config,
    });
    let (r, trajectory) = run_episode_observed(
        &mut env,
        &mut GtDetector::new(),
        &mut explorer,
        run,
        &episode,
        0,
        &mut |_, _| Ok(()),
    )
    .unwrap();
    // The explorer ran exactly as alone up to its STOP, which handed over instead of ending.
    let stop = r.exploration_stop.expect("a recorded exploration stop");
    assert_eq!(stop.step + 1, alone.steps);
    assert_eq!(stop.success_if_stopped, alone.metrics.success);
    // Its map, the last mile's angle, the step count going on.
    assert_eq!(probe.took_over, Some((true, 15.0)));
    assert_eq!(probe.first_step, Some(stop.step));
    assert_eq!(r.steps, stop.step + 3, "two turns and the STOP");
    assert_eq!(r.end_reason, "stop:last_mile:probe");
    // The turns were 15 deg, not exploration's 30.
    let yaw = |k: usize| trajectory.poses[k].yaw;
    let n = trajectory.poses.len();
    let turned = ((yaw(n - 2) - yaw(n - 4)).to_degrees() + 540.0).rem_euclid(360.0) - 180.0;
    assert!((turned - 30.0).abs() < 1e-3, "two turns gave {turned} deg");
}

#[test]
fn the_step_limit_holds_through_the_last_mile() {
    let (mut env, episode) = room(800);
    let mut explorer = RuleAgent::new(RuleConfig::default()).unwrap();
    let (alone, _) =
        run_episode(&mut env, &mut GtDetector::new(), &mut explorer, &episode, 0).unwrap();
    let limit = alone.steps + 5;
    let (mut env, episode) = room(limit);
    let mut probe = Probe {
        turns: 1000,
        ..Default::default()
    };
    let config = LastMileConfig::default();
    let run = Some(LastMileRun {
        agent: &mut probe,
        config: &config,
    });
    let (r, _) = run_episode_observed(
        &mut env,
        &mut GtDetector::new(),
        &mut explorer,
        run,
        &episode,
        0,
        &mut |_, _| Ok(()),
    )
    .unwrap();
    assert_eq!(r.steps, limit);
    assert_eq!(r.end_reason, "max_steps");
    assert!(r.exploration_stop.is_some());
}

#[test]
fn greedy_confidence_keeps_a_successful_stop_successful_here() {
    let (mut env, episode) = room(800);
    let mut explorer = RuleAgent::new(RuleConfig::default()).unwrap();
    let mut greedy = GreedyLastMile::new(GreedyConfig::default());
    let config = LastMileConfig::default();
    let run = Some(LastMileRun {
        agent: &mut greedy,
        config: &config,
    });
    let (r, _) = run_episode_observed(
        &mut env,
        &mut GtDetector::new(),
        &mut explorer,
        run,
        &episode,
        0,
        &mut |_, _| Ok(()),
    )
    .unwrap();
    assert!(r.exploration_stop.is_some());
    assert!(r.end_reason.starts_with("stop:last_mile:"), "{r:?}");
    assert!(r.metrics.success, "{r:?}");
}

/// Runs Rule* in the room followed by `probe` with `config`.
fn with_probe(probe: &mut Probe, config: &LastMileConfig) -> aprr_eval::EpisodeResult {
    let (mut env, episode) = room(800);
    let mut explorer = RuleAgent::new(RuleConfig::default()).unwrap();
    let run = Some(LastMileRun {
        agent: probe,
        config,
    });
    run_episode_observed(
        &mut env,
        &mut GtDetector::new(),
        &mut explorer,
        run,
        &episode,
        0,
        &mut |_, _| Ok(()),
    )
    .unwrap()
    .0
}

/// After `max_steps` last-mile steps the evaluator stops the robot where it is.
#[test]
fn the_last_mile_budget_ends_in_a_stop() {
    let mut probe = Probe {
        turns: 1000,
        ..Default::default()
    };
    let config = LastMileConfig {
        max_steps: 7,
        ..LastMileConfig::default()
    };
    let r = with_probe(&mut probe, &config);
    let stop = r.exploration_stop.unwrap();
    assert_eq!(r.steps, stop.step + 7);
    assert_eq!(r.end_reason, "stop:last_mile:budget");
    assert_eq!(probe.acted, 7);
}

/// With `hand_over = confirmed` the last mile takes over as soon as Rule* has confirmed the
/// target within the distance: before its own STOP, and the farther the distance the sooner.
#[test]
fn a_confirmed_target_hands_over_before_the_exploration_stop() {
    let at = |hand_over, confirm_distance_m| {
        let mut probe = Probe::default();
        let config = LastMileConfig {
            hand_over,
            confirm_distance_m,
            ..LastMileConfig::default()
        };
        with_probe(&mut probe, &config).exploration_stop.unwrap()
    };
    let at_stop = at(HandOver::Stop, 2.0);
    assert!(!at_stop.confirmed);
    let near = at(HandOver::Confirmed, 2.0);
    let far = at(HandOver::Confirmed, 10.0);
    assert!(near.confirmed && far.confirmed, "{near:?} {far:?}");
    assert!(near.step < at_stop.step, "{near:?} vs {at_stop:?}");
    assert!(far.step <= near.step, "{far:?} vs {near:?}");
}

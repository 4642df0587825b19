//! Runs one episode: perception, agent and simulator in a loop, then the metrics.

use crate::episode_result::{EpisodeResult, ExplorationStop, MixtureStats};
use crate::error::{EvalError, EvalResult};
use crate::metrics::EpisodeMetrics;
use aprr_agent::{Agent, HandOver, LastMile, LastMileConfig, Percept};
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{EndReason, Env, Episode};
use aprr_sim_perception::{SimFrame, SimPerception};
use aprr_types::{Action, Pose2, RgbImage};
use std::time::Instant;

/// What happened in an episode, for pictures.
#[derive(Clone, Debug, Default)]
pub struct Trajectory {
    /// World poses, start first.
    pub poses: Vec<Pose2>,
    /// The last frames (as many as asked for).
    pub frames: Vec<RgbImage>,
}

/// The seed of the perception's random stream in an episode: a function of the episode alone,
/// so results do not depend on which worker ran it.
pub fn perception_seed(episode: &Episode) -> u64 {
    0x5eed_0000_0000_0000 ^ ((episode.split as u64) << 40) ^ episode.id.0 as u64
}

/// A last-mile agent and its parameters, for an episode that has a last mile.
pub struct LastMileRun<'a> {
    /// The agent that takes over at the exploration agent's STOP (or on a confirmed target,
    /// with `hand_over = confirmed`).
    pub agent: &'a mut dyn LastMile,
    /// Its turn angle, step budget and hand-over point.
    pub config: &'a LastMileConfig,
}

/// Runs `episode` to its end, keeping the last `keep_frames` RGB frames.
pub fn run_episode(
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut dyn Agent,
    episode: &Episode,
    keep_frames: usize,
) -> EvalResult<(EpisodeResult, Trajectory)> {
    run_episode_observed(
        env,
        detector,
        agent,
        None,
        episode,
        keep_frames,
        &mut |_, _| Ok(()),
    )
}

/// [`run_episode`] with an optional last mile (the exploration agent's STOP, or its confirming
/// the target nearby, hands over to it: same episode, same step count and limit, a budget of its
/// own; the simulator turns by its angle from then on), calling
/// `observe(env, step)` on every frame an agent is about to act on (step 0 is the frame after the
/// reset); an error from `observe` ends the episode with that error.
pub fn run_episode_observed(
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut dyn Agent,
    mut last_mile: Option<LastMileRun<'_>>,
    episode: &Episode,
    keep_frames: usize,
    observe: &mut dyn FnMut(&Env, u32) -> EvalResult<()>,
) -> EvalResult<(EpisodeResult, Trajectory)> {
    let t0 = Instant::now();
    env.reset(episode)?;
    let start = glam::Vec2::new(episode.start.x, episode.start.y);
    let shortest = env
        .geometry()
        .map_or(f32::INFINITY, |g| g.field.distance_at(start));
    detector.reset(perception_seed(episode));
    agent.reset(episode.goal);
    let vocabulary = Vocabulary::for_goal(episode.goal);
    let mut detections = Detections::default();
    let mut trajectory = Trajectory {
        poses: vec![episode.start],
        frames: Vec::new(),
    };
    let mut path = 0.0f32;
    let mut first_stoppable_step = None;
    let mut step = 0u32;
    let mut handed_over: Option<ExplorationStop> = None;
    let (mut last_mile_steps, mut budget_spent) = (0u32, false);
    if let Some(lm) = last_mile.as_mut() {
        lm.agent.reset(episode.goal);
    }
    let last = loop {
        observe(env, step)?;
        step += 1;
        let (mut action, hand_over) = {
            let obs = env.observation().expect("reset sets an observation");
            let frame = SimFrame::of(env).expect("reset sets an observation");
            detector.detect(&frame, &vocabulary, &mut detections)?;
            let percept = Percept {
                observation: obs,
                detections: &detections,
            };
            match (&mut last_mile, handed_over.is_some()) {
                (Some(lm), true) => (lm.agent.act(&percept), false),
                (lm, _) => {
                    let a = agent.act(&percept);
                    let hands_over = lm
                        .as_ref()
                        .is_some_and(|lm| a == Action::Stop || confirmed_near(&*agent, lm));
                    (a, hands_over)
                }
            }
        };
        if let Some(message) = agent.take_failure() {
            return Err(EvalError::Agent {
                episode: episode.id.0,
                message,
            });
        }
        if hand_over && let Some(lm) = last_mile.as_mut() {
            let pose = *trajectory.poses.last().expect("start pose");
            let confirmed = action != Action::Stop;
            handed_over = Some(ExplorationStop::at(
                step - 1,
                pose,
                env.privileged().as_ref(),
                confirmed,
            ));
            env.set_turn_angle_deg(lm.config.turn_deg);
            lm.agent.take_over(agent.semantic_map(), lm.config.turn_deg);
            let obs = env.observation().expect("reset sets an observation");
            action = lm.agent.act(&Percept {
                observation: obs,
                detections: &detections,
            });
        }
        if let Some(lm) = last_mile.as_ref().filter(|_| handed_over.is_some()) {
            last_mile_steps += 1;
            if last_mile_steps >= lm.config.max_steps && action != Action::Stop {
                // The last mile's budget is spent: the robot stops where it is.
                action = Action::Stop;
                budget_spent = true;
            }
        }
        let before = *trajectory.poses.last().expect("start pose");
        let r = env.step(action)?;
        let p = r.privileged;
        path += before.distance(&p.pose);
        trajectory.poses.push(p.pose);
        if p.success_if_stopped && first_stoppable_step.is_none() {
            first_stoppable_step = Some(p.steps);
        }
        if keep_frames > 0 {
            if trajectory.frames.len() == keep_frames {
                trajectory.frames.remove(0);
            }
            trajectory.frames.push(r.observation.rgb.clone());
        }
        if r.done {
            break p;
        }
    };
    let m = EpisodeMetrics::from_final(&last, shortest, path, &env.config().episode);
    let end_reason = match (last.end, &last_mile, handed_over.is_some()) {
        (Some(EndReason::Stop), Some(_), true) if budget_spent => {
            "stop:last_mile:budget".to_string()
        }
        (Some(EndReason::Stop), Some(lm), true) => format!(
            "stop:last_mile:{}",
            lm.agent.stop_reason().unwrap_or("agent")
        ),
        (Some(EndReason::Stop), _, _) => {
            format!("stop:{}", agent.stop_reason().unwrap_or("agent"))
        }
        _ => "max_steps".to_string(),
    };
    let result = EpisodeResult {
        episode: episode.id.0,
        home: episode.home.0,
        goal: episode.goal.to_string(),
        metrics: m,
        steps: last.steps,
        collisions: last.collisions,
        path_length_m: path,
        shortest_path_m: shortest,
        final_coverage: last.target_coverage,
        first_stoppable_step,
        end_reason,
        exploration_stop: handed_over,
        mixture: agent
            .mixture()
            .map(|(mean_lambda, overrule_share)| MixtureStats {
                mean_lambda,
                overrule_share,
            }),
        wall_s: t0.elapsed().as_secs_f64(),
    };
    Ok((result, trajectory))
}

/// Whether the exploration agent has confirmed the target within the last mile's hand-over
/// distance (with `hand_over = confirmed`).
fn confirmed_near(agent: &dyn Agent, lm: &LastMileRun<'_>) -> bool {
    lm.config.hand_over == HandOver::Confirmed
        && agent
            .confirmed_target_distance()
            .is_some_and(|d| d <= lm.config.confirm_distance_m)
}

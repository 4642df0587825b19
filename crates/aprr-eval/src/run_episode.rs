//! Runs one episode: perception, agent and simulator in a loop, then the metrics.

use crate::episode_result::EpisodeResult;
use crate::error::EvalResult;
use crate::metrics::EpisodeMetrics;
use aprr_agent::{Agent, Percept};
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{EndReason, Env, Episode};
use aprr_sim_perception::{SimFrame, SimPerception};
use aprr_types::{Pose2, RgbImage};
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

/// Runs `episode` to its end, keeping the last `keep_frames` RGB frames.
pub fn run_episode(
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut dyn Agent,
    episode: &Episode,
    keep_frames: usize,
) -> EvalResult<(EpisodeResult, Trajectory)> {
    run_episode_observed(env, detector, agent, episode, keep_frames, &mut |_, _| {
        Ok(())
    })
}

/// [`run_episode`], calling `observe(env, step)` on every frame the agent is about to act on
/// (step 0 is the frame after the reset); an error from it ends the episode with that error.
pub fn run_episode_observed(
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut dyn Agent,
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
    let last = loop {
        observe(env, step)?;
        step += 1;
        let action = {
            let obs = env.observation().expect("reset sets an observation");
            let frame = SimFrame::of(env).expect("reset sets an observation");
            detector.detect(&frame, &vocabulary, &mut detections)?;
            agent.act(&Percept {
                observation: obs,
                detections: &detections,
            })
        };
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
    let end_reason = match last.end {
        Some(EndReason::Stop) => format!("stop:{}", agent.stop_reason().unwrap_or("agent")),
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
        wall_s: t0.elapsed().as_secs_f64(),
    };
    Ok((result, trajectory))
}

//! A scripted walk for recording frames and drawing maps: a 12-turn panorama, then forward until
//! a collision, then one to three turns in a seeded random direction, with an occasional random
//! turn. It reads the simulator's collision flag: it is a test script, not an agent.

use anyhow::{Context, Result};
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{Env, Episode};
use aprr_sim_perception::{GtDetector, SimFrame, SimPerception};
use aprr_types::{Action, Observation};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// One recorded step: the observation, the ground-truth detections and the action that led to it.
pub struct Recorded {
    /// Observation after the action.
    pub observation: Observation,
    /// `gt` detections of the goal vocabulary.
    pub detections: Detections,
    /// The action taken before this observation (`None` at reset).
    pub last_action: Option<Action>,
}

/// Runs the walk for `steps` steps of `episode` and returns every frame (reset included).
pub fn record_walk(
    env: &mut Env,
    episode: &Episode,
    steps: u32,
    seed: u64,
) -> Result<Vec<Recorded>> {
    let vocab = Vocabulary::for_goal(episode.goal);
    let mut detector = GtDetector::new();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ episode.id.0 as u64);
    let mut frames = Vec::with_capacity(steps as usize + 1);
    let detect = |env: &Env, _obs: &Observation, detector: &mut GtDetector| -> Result<Detections> {
        let mut d = Detections::default();
        let frame = SimFrame::of(env).context("no frame before the episode's reset")?;
        detector.detect(&frame, &vocab, &mut d)?;
        Ok(d)
    };
    let obs = env.reset(episode)?.clone();
    let detections = detect(env, &obs, &mut detector)?;
    frames.push(Recorded {
        observation: obs,
        detections,
        last_action: None,
    });
    let (mut turns_left, mut turn) = (0u32, Action::TurnLeft);
    for k in 0..steps {
        let action = if k < 12 {
            Action::TurnLeft
        } else if turns_left > 0 {
            turns_left -= 1;
            turn
        } else if rng.random_bool(0.05) {
            [Action::TurnLeft, Action::TurnRight][rng.random_range(0..2)]
        } else {
            Action::MoveForward
        };
        let r = env.step(action)?;
        let (collided, done) = (r.privileged.collided, r.done);
        let obs = r.observation.clone();
        if collided {
            turns_left = rng.random_range(1..=3);
            turn = [Action::TurnLeft, Action::TurnRight][rng.random_range(0..2)];
        }
        let detections = detect(env, &obs, &mut detector)?;
        frames.push(Recorded {
            observation: obs,
            detections,
            last_action: Some(action),
        });
        if done {
            break;
        }
    }
    Ok(frames)
}

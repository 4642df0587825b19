//! Runs one episode: perception, agent and simulator in a loop, then the metrics; with several
//! last miles, one exploration shared by all of them up to each one's hand-over.

use crate::episode_progress::EpisodeProgress;
use crate::episode_result::EpisodeResult;
use crate::error::{EvalError, EvalResult};
use aprr_agent::{Agent, HandOver, LastMile, LastMileConfig};
use aprr_sim::{Env, Episode};
use aprr_sim_perception::SimPerception;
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
    last_mile: Option<LastMileRun<'_>>,
    episode: &Episode,
    keep_frames: usize,
    observe: &mut dyn FnMut(&Env, u32) -> EvalResult<()>,
) -> EvalResult<(EpisodeResult, Trajectory)> {
    let mut branches = [last_mile];
    let mut out = run_episode_branches(
        env,
        detector,
        agent,
        &mut branches,
        episode,
        keep_frames,
        observe,
    )?;
    Ok(out.pop().expect("one result per branch"))
}

/// Runs `episode` once for each of `branches` (a last mile, or none), as
/// [`run_episode_observed`] would run it with that branch alone, but with the exploration
/// agent's steps shared: the branches follow one exploration until a branch's hand-over, where
/// the episode (simulator, detector, loop state) is copied and that branch goes on in its copy
/// to its end, while the others go on with the exploration. Returns one result per branch, in
/// order, each the same as the branch's own run gives (wall times aside: each counts the shared
/// steps and its own, not the other branches'). `observe` sees every frame any branch acts on. A
/// detector that cannot be copied ([`SimPerception::fork`]) is an error when a branch must leave
/// while others go on.
pub fn run_episode_branches(
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut dyn Agent,
    branches: &mut [Option<LastMileRun<'_>>],
    episode: &Episode,
    keep_frames: usize,
    observe: &mut dyn FnMut(&Env, u32) -> EvalResult<()>,
) -> EvalResult<Vec<(EpisodeResult, Trajectory)>> {
    let mut p = EpisodeProgress::start(env, detector, agent, branches, episode)?;
    let mut results: Vec<Option<(EpisodeResult, Trajectory)>> = vec![None; branches.len()];
    // The branches still following the exploration agent.
    let mut following: Vec<usize> = (0..branches.len()).collect();
    'episode: loop {
        observe(env, p.step)?;
        p.perceive(env, detector)?;
        let action = agent.act(&p.percept(env));
        p.check(agent)?;
        let (leaving, staying): (Vec<usize>, Vec<usize>) = following.iter().partition(|&&i| {
            branches[i]
                .as_ref()
                .is_some_and(|lm| action == Action::Stop || confirmed_near(&*agent, lm))
        });
        for (k, &i) in leaving.iter().enumerate() {
            let lm = branches[i]
                .as_mut()
                .expect("a leaving branch has a last mile");
            if staying.is_empty() && k + 1 == leaving.len() {
                // The last branch to leave goes on in the episode itself.
                let r = last_mile(p, env, detector, agent, lm, action, keep_frames, observe)?;
                results[i] = Some(r);
                break 'episode;
            }
            let t = Instant::now();
            let mut branch_env = env.clone();
            let mut branch_detector = detector.fork().ok_or_else(|| {
                EvalError::Invalid(
                    "this detector cannot be copied, so an episode cannot branch at a \
                     hand-over: evaluate one last mile at a time"
                        .into(),
                )
            })?;
            let r = last_mile(
                p.clone(),
                &mut branch_env,
                branch_detector.as_mut(),
                agent,
                lm,
                action,
                keep_frames,
                observe,
            )?;
            results[i] = Some(r);
            p.spent_elsewhere(t.elapsed());
        }
        following = staying;
        if let Some(last) = p.execute(env, action, keep_frames)? {
            // Every branch still following ends here, the same way.
            let r = p.finish(env, &*agent, None, last);
            for &i in &following {
                results[i] = Some(r.clone());
            }
            break;
        }
    }
    Ok(results
        .into_iter()
        .map(|r| r.expect("every branch ends"))
        .collect())
}

/// The episode `p` from the hand-over to `lm` (the exploration agent chose `explored` on this
/// frame) to its end.
#[allow(clippy::too_many_arguments)]
fn last_mile(
    mut p: EpisodeProgress,
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut dyn Agent,
    lm: &mut LastMileRun<'_>,
    explored: Action,
    keep_frames: usize,
    observe: &mut dyn FnMut(&Env, u32) -> EvalResult<()>,
) -> EvalResult<(EpisodeResult, Trajectory)> {
    let mut action = p.hand_over(env, &*agent, lm, explored);
    loop {
        action = p.within_budget(lm, action);
        if let Some(last) = p.execute(env, action, keep_frames)? {
            return Ok(p.finish(env, &*agent, Some(&*lm.agent), last));
        }
        observe(env, p.step)?;
        p.perceive(env, detector)?;
        action = lm.agent.act(&p.percept(env));
        p.check(agent)?;
    }
}

/// Whether the exploration agent has confirmed the target within the last mile's hand-over
/// distance (with `hand_over = confirmed`).
fn confirmed_near(agent: &dyn Agent, lm: &LastMileRun<'_>) -> bool {
    lm.config.hand_over == HandOver::Confirmed
        && agent
            .confirmed_target_distance()
            .is_some_and(|d| d <= lm.config.confirm_distance_m)
}

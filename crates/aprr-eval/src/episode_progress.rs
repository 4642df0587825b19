//! An episode between two steps: everything the episode loop carries from one step to the next
//! (the simulator and the detector aside). A clone, with a clone of the simulator and a fork of
//! the detector, is a branch of the episode that goes on independently.

use crate::episode_result::{EpisodeResult, ExplorationStop, MixtureStats};
use crate::error::{EvalError, EvalResult};
use crate::metrics::EpisodeMetrics;
use crate::run_episode::{LastMileRun, Trajectory, perception_seed};
use aprr_agent::{Agent, LastMile, Percept};
use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{EndReason, Env, Episode, Privileged};
use aprr_sim_perception::{SimFrame, SimPerception};
use aprr_types::Action;
use std::time::{Duration, Instant};

/// The loop's state of one episode (or of one branch of it).
#[derive(Clone)]
pub(crate) struct EpisodeProgress {
    episode: Episode,
    /// When the episode started, and the time spent since on other branches (not this one's).
    t0: Instant,
    away: Duration,
    /// Geodesic distance from the start to the nearest viewpoint (m).
    shortest: f32,
    vocabulary: Vocabulary,
    detections: Detections,
    trajectory: Trajectory,
    path: f32,
    first_stoppable_step: Option<u32>,
    /// Frames acted on so far (the one being acted on included).
    pub(crate) step: u32,
    handed_over: Option<ExplorationStop>,
    last_mile_steps: u32,
    budget_spent: bool,
}

impl EpisodeProgress {
    /// Resets the simulator, the detector, the exploration agent and every last mile for
    /// `episode`.
    pub(crate) fn start(
        env: &mut Env,
        detector: &mut dyn SimPerception,
        agent: &mut dyn Agent,
        last_miles: &mut [Option<LastMileRun<'_>>],
        episode: &Episode,
    ) -> EvalResult<Self> {
        let t0 = Instant::now();
        env.reset(episode)?;
        let start = glam::Vec2::new(episode.start.x, episode.start.y);
        let shortest = env
            .geometry()
            .map_or(f32::INFINITY, |g| g.field.distance_at(start));
        detector.reset(perception_seed(episode));
        agent.reset(episode.goal);
        for lm in last_miles.iter_mut().flatten() {
            lm.agent.reset(episode.goal);
        }
        Ok(Self {
            episode: *episode,
            t0,
            away: Duration::ZERO,
            shortest,
            vocabulary: Vocabulary::for_goal(episode.goal),
            detections: Detections::default(),
            trajectory: Trajectory {
                poses: vec![episode.start],
                frames: Vec::new(),
            },
            path: 0.0,
            first_stoppable_step: None,
            step: 0,
            handed_over: None,
            last_mile_steps: 0,
            budget_spent: false,
        })
    }

    /// Counts the frame about to be acted on and runs the detector on it.
    pub(crate) fn perceive(
        &mut self,
        env: &Env,
        detector: &mut dyn SimPerception,
    ) -> EvalResult<()> {
        self.step += 1;
        let frame = SimFrame::of(env).expect("reset sets an observation");
        detector.detect(&frame, &self.vocabulary, &mut self.detections)?;
        Ok(())
    }

    /// What an agent acts on now.
    pub(crate) fn percept<'a>(&'a self, env: &'a Env) -> Percept<'a> {
        Percept {
            observation: env.observation().expect("reset sets an observation"),
            detections: &self.detections,
        }
    }

    /// The error of an agent that failed on this step, if it did.
    pub(crate) fn check(&self, agent: &mut dyn Agent) -> EvalResult<()> {
        match agent.take_failure() {
            Some(message) => Err(EvalError::Agent {
                episode: self.episode.id.0,
                message,
            }),
            None => Ok(()),
        }
    }

    /// Hands the episode over to `lm` after the exploration agent chose `explored` on this
    /// frame: records where, turns by the last mile's angle from now on, gives it the exploration
    /// agent's map and returns the last mile's action on the same frame.
    pub(crate) fn hand_over(
        &mut self,
        env: &mut Env,
        agent: &dyn Agent,
        lm: &mut LastMileRun<'_>,
        explored: Action,
    ) -> Action {
        let pose = *self.trajectory.poses.last().expect("start pose");
        self.handed_over = Some(ExplorationStop::at(
            self.step - 1,
            pose,
            env.privileged().as_ref(),
            explored != Action::Stop,
        ));
        env.set_turn_angle_deg(lm.config.turn_deg);
        lm.agent.take_over(agent.semantic_map(), lm.config.turn_deg);
        lm.agent.act(&self.percept(env))
    }

    /// The last mile's `action`, or STOP once its step budget is spent.
    pub(crate) fn within_budget(&mut self, lm: &LastMileRun<'_>, action: Action) -> Action {
        self.last_mile_steps += 1;
        if self.last_mile_steps >= lm.config.max_steps && action != Action::Stop {
            // The last mile's budget is spent: the robot stops where it is.
            self.budget_spent = true;
            return Action::Stop;
        }
        action
    }

    /// Executes `action`, keeping the last `keep_frames` frames; the final ground truth when the
    /// episode has ended.
    pub(crate) fn execute(
        &mut self,
        env: &mut Env,
        action: Action,
        keep_frames: usize,
    ) -> EvalResult<Option<Privileged>> {
        let before = *self.trajectory.poses.last().expect("start pose");
        let r = env.step(action)?;
        let p = r.privileged;
        self.path += before.distance(&p.pose);
        self.trajectory.poses.push(p.pose);
        if p.success_if_stopped && self.first_stoppable_step.is_none() {
            self.first_stoppable_step = Some(p.steps);
        }
        if keep_frames > 0 {
            if self.trajectory.frames.len() == keep_frames {
                self.trajectory.frames.remove(0);
            }
            self.trajectory.frames.push(r.observation.rgb.clone());
        }
        Ok(r.done.then_some(p))
    }

    /// Counts `elapsed` as spent on another branch, not on this one.
    pub(crate) fn spent_elsewhere(&mut self, elapsed: Duration) {
        self.away += elapsed;
    }

    /// The episode's record and trajectory, given its final ground truth; `last_mile` is the
    /// last mile that took over (`None` when none did).
    pub(crate) fn finish(
        self,
        env: &Env,
        agent: &dyn Agent,
        last_mile: Option<&dyn LastMile>,
        last: Privileged,
    ) -> (EpisodeResult, Trajectory) {
        let m = EpisodeMetrics::from_final(&last, self.shortest, self.path, &env.config().episode);
        let end_reason = match (last.end, last_mile) {
            (Some(EndReason::Stop), Some(_)) if self.budget_spent => {
                "stop:last_mile:budget".to_string()
            }
            (Some(EndReason::Stop), Some(lm)) => {
                format!("stop:last_mile:{}", lm.stop_reason().unwrap_or("agent"))
            }
            (Some(EndReason::Stop), None) => {
                format!("stop:{}", agent.stop_reason().unwrap_or("agent"))
            }
            _ => "max_steps".to_string(),
        };
        let episode = &self.episode;
        let result = EpisodeResult {
            episode: episode.id.0,
            home: episode.home.0,
            goal: episode.goal.to_string(),
            metrics: m,
            steps: last.steps,
            collisions: last.collisions,
            path_length_m: self.path,
            shortest_path_m: self.shortest,
            final_coverage: last.target_coverage,
            first_stoppable_step: self.first_stoppable_step,
            end_reason,
            exploration_stop: self.handed_over,
            mixture: agent
                .mixture()
                .map(|(mean_lambda, overrule_share)| MixtureStats {
                    mean_lambda,
                    overrule_share,
                }),
            wall_s: self.t0.elapsed().saturating_sub(self.away).as_secs_f64(),
        };
        (result, self.trajectory)
    }
}

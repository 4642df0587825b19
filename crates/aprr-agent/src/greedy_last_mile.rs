//! `greedy-confidence`, a non-learned last mile (ours; the baseline that tells how much of a
//! learned last mile's gain is learning and how much is simply looking again). From the pose
//! where exploration stopped it
//!
//! 1. scans: turns `scan_turns` steps of alpha to each side, scoring every view, and turns back
//!    to the best one (score = the goal's best detection confidence + 0.5 min(1, mask pixels /
//!    400), 0 when the goal is not detected);
//! 2. approaches: while the goal's mask lies farther than `stop_depth_m` (its median z-depth),
//!    turns towards its centroid when it is more than alpha / 2 off the optical axis, else steps
//!    forward; a forward step that does not move the agent (a collision) twice ends the approach;
//! 3. centres the goal (turns while its centroid is more than alpha / 2 off the axis, at most 3
//!    turns) and stops: facing the object is what oriented success asks for.
//!
//! It stops at once when the goal is not seen in the scan, and after `max_steps` in any case. It
//! reads only the observation and the detections.

use crate::agent::{Agent, Percept};
use crate::last_mile::LastMile;
use aprr_map::{CameraIntrinsics, SemanticMap};
use aprr_perception::{Category, Detection};
use aprr_types::{Action, Goal};
use serde::{Deserialize, Serialize};

/// Parameters of `greedy-confidence`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GreedyConfig {
    /// Turns of alpha to each side in the scan (ours: 3, +-45 deg at alpha 15).
    pub scan_turns: u32,
    /// Median z-depth of the goal's mask at which the approach ends, m (ours: 0.95, about 0.8 m
    /// horizontally for an object on a table under the 1.31 m camera tilted 30 deg down).
    pub stop_depth_m: f32,
    /// Steps before it stops in any case (ours: 60).
    pub max_steps: u32,
    /// The camera (for the goal's bearing).
    pub camera: CameraIntrinsics,
}

impl Default for GreedyConfig {
    fn default() -> Self {
        Self {
            scan_turns: 3,
            stop_depth_m: 0.95,
            max_steps: 60,
            camera: CameraIntrinsics::default(),
        }
    }
}

/// Where the greedy last mile is.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Scanning: `done` turns taken out of the scan's plan.
    Scan { done: u32 },
    /// Turning back to the best view of the scan: `left` signed turns to go (+ left).
    Return { left: i32 },
    /// Approaching the goal.
    Approach,
    /// Stopped.
    Done,
}

/// The greedy-confidence last mile.
#[derive(Debug)]
pub struct GreedyLastMile {
    config: GreedyConfig,
    goal: Option<Category>,
    phase: Phase,
    /// Heading offset from the hand-over heading, in turns of alpha (+ left).
    offset: i32,
    /// Best score and its offset seen in the scan.
    best: (f32, i32),
    /// Turns taken to centre the goal at the end.
    centring: u32,
    turn_deg: f32,
    steps: u32,
    blocked: u32,
    last_gps: Option<[f32; 2]>,
    last_action: Action,
    stop_reason: Option<&'static str>,
}

impl GreedyLastMile {
    /// A greedy last mile with `config`.
    pub fn new(config: GreedyConfig) -> Self {
        Self {
            config,
            goal: None,
            phase: Phase::Done,
            offset: 0,
            best: (0.0, 0),
            centring: 0,
            turn_deg: 15.0,
            steps: 0,
            blocked: 0,
            last_gps: None,
            last_action: Action::Stop,
            stop_reason: None,
        }
    }

    fn target<'a>(&self, p: &'a Percept<'_>) -> Option<&'a Detection> {
        self.goal.and_then(|g| p.detections.best(g))
    }

    /// The view's score (module docs).
    fn score(&self, p: &Percept<'_>) -> f32 {
        self.target(p).map_or(0.0, |d| {
            d.confidence + 0.5 * (d.mask.len() as f32 / 400.0).min(1.0)
        })
    }

    /// The goal mask's median z-depth and its bearing off the optical axis (rad, + left).
    fn range_and_bearing(&self, p: &Percept<'_>, d: &Detection) -> (f32, f32) {
        let depth = &p.observation.depth;
        let mut z: Vec<f32> = d
            .mask
            .iter()
            .map(|&i| depth.data[i as usize])
            .filter(|&v| v > 0.0)
            .collect();
        z.sort_by(f32::total_cmp);
        let median = z.get(z.len() / 2).copied().unwrap_or(f32::INFINITY);
        let w = depth.width as f32;
        let cx = d
            .mask
            .iter()
            .map(|&i| (i as usize % depth.width) as f32 + 0.5)
            .sum::<f32>()
            / d.mask.len().max(1) as f32;
        let focal = (w / 2.0) / (self.config.camera.hfov_deg.to_radians() / 2.0).tan();
        (median, -((cx - w / 2.0) / focal).atan())
    }

    fn stop(&mut self, reason: &'static str) -> Action {
        self.phase = Phase::Done;
        self.stop_reason = Some(reason);
        Action::Stop
    }

    fn turn(&mut self, left: bool) -> Action {
        self.offset += if left { 1 } else { -1 };
        if left {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    }

    /// The scan's plan: `n` turns left, `2n` right, then back to the best.
    fn scan(&mut self, p: &Percept<'_>, done: u32) -> Action {
        let n = self.config.scan_turns;
        let s = self.score(p);
        if s > self.best.0 {
            self.best = (s, self.offset);
        }
        if done < 3 * n {
            self.phase = Phase::Scan { done: done + 1 };
            return self.turn(done < n);
        }
        if self.best.0 <= 0.0 {
            return self.stop("goal_not_seen");
        }
        self.phase = Phase::Return {
            left: self.best.1 - self.offset,
        };
        self.act_now(p)
    }

    fn approach(&mut self, p: &Percept<'_>) -> Action {
        let moved = self.last_gps.is_some_and(|g| g != p.observation.gps);
        if self.last_action == Action::MoveForward && !moved {
            self.blocked += 1;
        }
        let Some(d) = self.target(p) else {
            return self.stop("goal_lost");
        };
        let (range, bearing) = self.range_and_bearing(p, d);
        let half_turn = self.turn_rad() / 2.0;
        if range <= self.config.stop_depth_m || self.blocked >= 2 {
            if bearing.abs() > half_turn && self.centring < 3 {
                self.centring += 1;
                return self.turn(bearing > 0.0);
            }
            return self.stop("centred");
        }
        if bearing.abs() > half_turn {
            return self.turn(bearing > 0.0);
        }
        Action::MoveForward
    }

    fn turn_rad(&self) -> f32 {
        self.turn_deg.to_radians()
    }

    /// The action of the current phase.
    fn act_now(&mut self, p: &Percept<'_>) -> Action {
        match self.phase {
            Phase::Scan { done } => self.scan(p, done),
            Phase::Return { left } if left != 0 => {
                self.phase = Phase::Return {
                    left: left - left.signum(),
                };
                self.turn(left > 0)
            }
            Phase::Return { .. } => {
                self.phase = Phase::Approach;
                self.approach(p)
            }
            Phase::Approach => self.approach(p),
            Phase::Done => Action::Stop,
        }
    }
}

impl Agent for GreedyLastMile {
    fn reset(&mut self, goal: Goal) {
        *self = Self::new(self.config.clone());
        self.goal = Some(Category::Object(goal.object));
    }

    fn act(&mut self, percept: &Percept<'_>) -> Action {
        self.steps += 1;
        let action = if self.steps > self.config.max_steps && self.phase != Phase::Done {
            self.stop("step_budget")
        } else {
            self.act_now(percept)
        };
        self.last_gps = Some(percept.observation.gps);
        self.last_action = action;
        action
    }

    fn stop_reason(&self) -> Option<&'static str> {
        self.stop_reason
    }
}

impl LastMile for GreedyLastMile {
    fn take_over(&mut self, _map: Option<&SemanticMap>, turn_deg: f32) {
        let goal = self.goal;
        *self = Self::new(self.config.clone());
        self.goal = goal;
        self.turn_deg = turn_deg;
        self.phase = Phase::Scan { done: 0 };
    }
}

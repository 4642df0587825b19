//! Rule* (TASK.md section 6): home-robot's OVMM heuristic agent as refined by UniTeam: a 12-turn
//! panorama at the start; goal priority object-on-start-receptacle > start receptacles not yet
//! been close to > nearest frontier; replanning with a smaller dilation when a plan fails; loop
//! and stuck detection from the agent's own visit counts, blacklisting goals that keep failing;
//! collision marking (in the map update); and the stop rule: inside the goal region and facing the
//! goal within 20 deg. With the panorama, the receptacle visits and the blacklist switched off it
//! is the FBE baseline.
//!
//! As APRR's rule model its decision is a distribution over the four actions
//! ([`RuleAgent::action_distribution`]): the chosen action 0.75; the planner's runner-up 0.15 (the
//! turn towards the short-term goal when moving forward, moving forward when turning); the other
//! turn 0.1; STOP 0 (when STOP is chosen: 0.85, the moves 0.05 each). STOP gets nothing unless
//! chosen: a rule model sampled from 800 times an episode would otherwise stop at random within
//! a few dozen steps.

use crate::agent::{Agent, Percept};
use crate::goal_cells::{object_on_start_receptacle, start_receptacles_not_close};
use crate::polo_frontier::{PoloConfig, PoloRanker};
use crate::polo_prior::PoloPrior;
use crate::stop_rule::heading_error_to;
use aprr_map::{GoalSpec, LentMarch, MapConfig, Plan, Planner, PlannerConfig, SemanticMap};
use aprr_perception::Vocabulary;
use aprr_types::{Action, Goal};
use glam::Vec2;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Rule* parameters (`configs/rule.toml`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RuleConfig {
    /// Turns of the initial panorama (12 x 30 deg, home-robot / UniTeam; FBE: 0).
    pub panorama_turns: u32,
    /// Visit start receptacles not yet been close to before frontiers (UniTeam; FBE: false).
    pub visit_receptacles: bool,
    /// Blacklist goals the agent is stuck or looping on (UniTeam; FBE: false).
    pub blacklist_failing_goals: bool,
    /// With nothing left to explore, go to the target seen anywhere, on whatever receptacle
    /// (ours; FBE: false).
    pub fall_back_to_any_object: bool,
    /// Object cells count only once the target was seen there in this many frames (ours: 2; a
    /// detector's false positives rarely repeat in one place).
    pub min_object_frames: u8,
    /// Object cells count as "on the start receptacle" within this distance of one, metres (0.3).
    pub on_receptacle_m: f32,
    /// Goal region around the object, metres (0.5, home-robot), widened to `object_far_radius_m`
    /// when no cell of it can be reached.
    pub object_radius_m: f32,
    /// The widened object goal region, metres (1.0, the OVMM viewpoint distance).
    pub object_far_radius_m: f32,
    /// Goal region around start receptacles, metres (0.8).
    pub receptacle_radius_m: f32,
    /// Stop when facing the object within this angle, degrees (20, TASK.md).
    pub stop_facing_deg: f32,
    /// A goal region this close on the dilated map counts as reached, metres (0.35): the
    /// planner's dilation (0.15 m) is smaller than the robot's radius (0.3 m), so the last part
    /// of a plan that hugs furniture cannot be driven.
    pub reach_tolerance_m: f32,
    /// Within this distance of the object, a collision while approaching it ends the approach:
    /// the robot is against the furniture the object rests on, metres (0.85: viewpoints lie
    /// within 1.0 m of the object, and a robot blocked farther out than this usually stands just
    /// outside them, so it replans around the collision instead; FBE keeps 1.0).
    pub blocked_near_object_m: f32,
    /// When no path is found with collision marks on the map, forget the marks and plan again
    /// (ours: true; marks of a grazed door frame can close a doorway; UniTeam keeps them).
    pub forget_collision_marks: bool,
    /// Steps over which the agent must have moved `stuck_distance_m` (20).
    pub stuck_window: usize,
    /// Displacement below which the agent counts as stuck, metres (0.3).
    pub stuck_distance_m: f32,
    /// Visits of one cell after which the agent counts as looping (24).
    pub loop_visits: u16,
    /// Radius of the blacklisted disk around a failing goal, metres (0.5).
    pub blacklist_radius_m: f32,
    /// PoLo's frontier ranking (off: the nearest frontier).
    pub polo: PoloConfig,
    /// The map.
    pub map: MapConfig,
    /// The planner.
    pub planner: PlannerConfig,
}

impl Default for RuleConfig {
    fn default() -> Self {
        Self {
            panorama_turns: 12,
            visit_receptacles: true,
            blacklist_failing_goals: true,
            fall_back_to_any_object: true,
            min_object_frames: 2,
            on_receptacle_m: 0.3,
            object_radius_m: 0.5,
            object_far_radius_m: 1.0,
            receptacle_radius_m: 0.8,
            stop_facing_deg: 20.0,
            reach_tolerance_m: 0.35,
            blocked_near_object_m: 0.85,
            forget_collision_marks: true,
            stuck_window: 20,
            stuck_distance_m: 0.3,
            loop_visits: 24,
            blacklist_radius_m: 0.5,
            polo: PoloConfig::default(),
            map: MapConfig::default(),
            planner: PlannerConfig::default(),
        }
    }
}

impl RuleConfig {
    /// Reads a TOML file and its `base` files (missing fields take defaults, unknown fields are errors).
    pub fn from_toml_file(path: &std::path::Path) -> Result<Self, aprr_map::MapError> {
        let c: Self = aprr_config::load_toml(path).map_err(|e| aprr_map::MapError::Config {
            field: e.path().to_string(),
            message: e.message().to_string(),
        })?;
        c.validate().map_err(|e| e.in_file(path))?;
        Ok(c)
    }

    /// Checks every field, the map's and the planner's included.
    pub fn validate(&self) -> Result<(), aprr_map::MapError> {
        use aprr_config::{check_count, check_f32};
        let range = |e: aprr_config::RangeError| aprr_map::MapError::Config {
            field: e.field,
            message: format!("is {}, expected {}", e.value, e.expected),
        };
        check_count("panorama_turns", self.panorama_turns, 0, 1000).map_err(range)?;
        check_count("min_object_frames", self.min_object_frames, 1, 255).map_err(range)?;
        for (field, v) in [
            ("on_receptacle_m", self.on_receptacle_m),
            ("object_radius_m", self.object_radius_m),
            ("receptacle_radius_m", self.receptacle_radius_m),
            ("reach_tolerance_m", self.reach_tolerance_m),
            ("blocked_near_object_m", self.blocked_near_object_m),
            ("stuck_distance_m", self.stuck_distance_m),
            ("blacklist_radius_m", self.blacklist_radius_m),
        ] {
            check_f32(field, v, 0.0, 10.0).map_err(range)?;
        }
        check_f32(
            "object_far_radius_m",
            self.object_far_radius_m,
            self.object_radius_m,
            10.0,
        )
        .map_err(range)?;
        check_f32("stop_facing_deg", self.stop_facing_deg, 0.5, 180.0).map_err(range)?;
        check_f32(
            "polo.distance_scale_m",
            self.polo.distance_scale_m,
            0.1,
            100.0,
        )
        .map_err(range)?;
        check_count(
            "polo.min_cluster_cells",
            self.polo.min_cluster_cells,
            1,
            10_000,
        )
        .map_err(range)?;
        check_count("stuck_window", self.stuck_window, 1, 100_000).map_err(range)?;
        check_count("loop_visits", self.loop_visits, 1, u16::MAX).map_err(range)?;
        self.map.validate()?;
        self.planner.validate()
    }

    /// The FBE baseline: nearest frontier until the target is seen on a start receptacle, then
    /// to it and stop; no panorama, no receptacle visits, no blacklist, and its approach ends at
    /// the first collision within 1 m of the object.
    pub fn fbe() -> Self {
        Self {
            panorama_turns: 0,
            visit_receptacles: false,
            blacklist_failing_goals: false,
            blocked_near_object_m: 1.0,
            ..Self::default()
        }
    }

    /// The PoLo baseline (ours): FBE whose frontiers are ranked by the object-location prior
    /// against their distance instead of taken nearest first; a frontier it is stuck or
    /// looping on is blacklisted (a ranked goal, unlike the nearest, does not move by itself).
    pub fn polo() -> Self {
        Self {
            polo: PoloConfig {
                enabled: true,
                ..PoloConfig::default()
            },
            blacklist_failing_goals: true,
            ..Self::fbe()
        }
    }
}

/// What the agent is heading for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Target {
    Object,
    Receptacle,
    Frontier,
}

/// The Rule* agent (and, with [`RuleConfig::fbe`], FBE).
#[derive(Clone)]
pub struct RuleAgent {
    config: RuleConfig,
    map: SemanticMap,
    planner: Planner,
    vocabulary: Option<Vocabulary>,
    blacklist: Vec<u8>,
    steps: u32,
    last_action: Option<Action>,
    trail: Vec<Vec2>,
    distribution: [f32; 4],
    stop_reason: Option<&'static str>,
    cells: Vec<usize>,
    last_target: Option<&'static str>,
    last_plan: Option<Plan>,
    /// The last MOVE_FORWARD moved the robot less than 0.2 m (from GPS).
    blocked: bool,
    /// Once near the object and blocked, the agent only turns to face it and stops.
    final_approach: bool,
    /// The target object is detected in the current frame.
    target_visible: bool,
    /// Turns taken while facing the target without seeing it.
    search_turns: u32,
    /// The cell and its visit count when a goal was last given up there (loop detection).
    loop_mark: (usize, u16),
    /// PoLo's frontier ranking (`polo.enabled`).
    polo: Option<PoloRanker>,
}

impl RuleAgent {
    /// An agent with `config` (its map configuration validated); PoLo's ranking needs its
    /// prior ([`RuleAgent::with_polo_prior`]).
    pub fn new(config: RuleConfig) -> Result<Self, aprr_map::MapError> {
        if config.polo.enabled {
            return Err(aprr_map::MapError::Config {
                field: "polo.enabled".into(),
                message: "PoLo's frontier ranking needs its prior (models/polo_prior.json): \
                          RuleAgent::with_polo_prior"
                    .into(),
            });
        }
        Self::build(config, None)
    }

    /// An agent with `config` whose frontiers, when `polo.enabled`, are ranked by `prior`.
    pub fn with_polo_prior(
        config: RuleConfig,
        prior: Arc<PoloPrior>,
    ) -> Result<Self, aprr_map::MapError> {
        let ranker = config
            .polo
            .enabled
            .then(|| PoloRanker::new(config.polo.clone(), prior));
        Self::build(config, ranker)
    }

    fn build(config: RuleConfig, polo: Option<PoloRanker>) -> Result<Self, aprr_map::MapError> {
        config.validate()?;
        let map = SemanticMap::new(config.map.clone())?;
        let n = map.layer(aprr_map::Channel::Obstacle).len();
        Ok(Self {
            planner: Planner::new(config.planner.clone()),
            map,
            config,
            vocabulary: None,
            blacklist: vec![0; n],
            steps: 0,
            last_action: None,
            trail: Vec::new(),
            distribution: [0.25; 4],
            stop_reason: None,
            cells: Vec::new(),
            last_target: None,
            last_plan: None,
            blocked: false,
            final_approach: false,
            target_visible: false,
            search_turns: 0,
            loop_mark: (usize::MAX, 0),
            polo,
        })
    }

    /// The last decision's target and planner answer, for debugging.
    pub fn debug(&self) -> (Option<&'static str>, Option<Plan>) {
        (self.last_target, self.last_plan)
    }

    /// The agent's map (for pictures and the APRR policies).
    pub fn map(&self) -> &SemanticMap {
        &self.map
    }

    /// Lends its planner's last march ([`Planner::lend_march`]) to a planner of a map built
    /// from the same observations (APRR's policy fields); give it back with
    /// [`RuleAgent::take_back_march`] before the next step.
    pub fn lend_march(&mut self) -> Option<LentMarch> {
        self.planner.lend_march()
    }

    /// Takes back a march lent by [`RuleAgent::lend_march`].
    pub fn take_back_march(&mut self, march: LentMarch) {
        self.planner.take_back_march(march);
    }

    fn plan_to(&mut self, cells: &[usize], radius_m: f32) -> Plan {
        let (d, d_small) = (
            self.config.planner.dilation_cells,
            self.config.planner.replan_dilation_cells,
        );
        let goal = GoalSpec { cells, radius_m };
        let plan = self.planner.plan(&self.map, &goal, d);
        if !plan.no_path {
            return plan;
        }
        let plan = self.planner.plan(&self.map, &goal, d_small);
        if !plan.no_path || !self.map.has_collisions() || !self.config.forget_collision_marks {
            return plan;
        }
        // Collision marks can close a doorway the robot only grazed: forget them and retry.
        self.map.clear_collisions();
        self.planner.plan(&self.map, &goal, d_small)
    }

    /// Blacklists a disk around the goal cell nearest to the agent.
    fn blacklist_nearest(&mut self, cells: &[usize]) {
        let g = *self.map.geometry();
        let p = self.map.pose();
        let here = Vec2::new(p.x, p.y);
        let Some(&k) = cells.iter().min_by(|&&a, &&b| {
            let da = (g.center(a / g.cols, a % g.cols) - here).length_squared();
            let db = (g.center(b / g.cols, b % g.cols) - here).length_squared();
            da.total_cmp(&db).then(a.cmp(&b))
        }) else {
            return;
        };
        let r = (self.config.blacklist_radius_m / g.cell) as i64;
        let (kr, kc) = ((k / g.cols) as i64, (k % g.cols) as i64);
        for dr in -r..=r {
            for dc in -r..=r {
                let (rr, cc) = (kr + dr, kc + dc);
                if dr * dr + dc * dc <= r * r
                    && rr >= 0
                    && cc >= 0
                    && (rr as usize) < g.rows
                    && (cc as usize) < g.cols
                {
                    self.blacklist[g.index(rr as usize, cc as usize)] = 1;
                }
            }
        }
    }

    /// Stuck (little displacement over the window) or looping (a cell visited too often).
    fn failing(&self) -> bool {
        let w = self.config.stuck_window;
        let stuck = self.trail.len() > w
            && (self.trail[self.trail.len() - 1] - self.trail[self.trail.len() - 1 - w]).length()
                < self.config.stuck_distance_m;
        // Looping: this cell gained `loop_visits` visits since the agent last gave up a goal
        // here, so one busy cell (a doorway, a spot it turned on) triggers once, not every step.
        let cell = self.map.agent_cell();
        let visits = self.map.visits()[cell];
        let since = if self.loop_mark.0 == cell {
            visits.saturating_sub(self.loop_mark.1)
        } else {
            visits
        };
        stuck || since > self.config.loop_visits
    }

    /// The goal cells of the highest-priority target that has any.
    fn choose_target(&mut self) -> Option<Target> {
        let reach = (self.config.on_receptacle_m / self.config.map.cell_m).round() as usize;
        let mut cells = std::mem::take(&mut self.cells);
        object_on_start_receptacle(&self.map, reach, self.config.min_object_frames, &mut cells);
        cells.retain(|&k| self.blacklist[k] == 0);
        let mut target = (!cells.is_empty()).then_some(Target::Object);
        if target.is_none() && self.config.visit_receptacles {
            start_receptacles_not_close(&self.map, &self.blacklist, &mut cells);
            target = (!cells.is_empty()).then_some(Target::Receptacle);
        }
        if target.is_none() {
            self.map.frontier(&mut cells);
            cells.retain(|&k| self.blacklist[k] == 0);
            if let Some(polo) = &mut self.polo {
                polo.keep_best(&self.map, &mut cells);
            }
            target = (!cells.is_empty()).then_some(Target::Frontier);
        }
        if target.is_none() && self.config.fall_back_to_any_object {
            // Everything explored: the target seen anywhere (its receptacle may not have been
            // recognised) beats giving up.
            let obj = self.map.layer(aprr_map::Channel::Object);
            cells.clear();
            let hits = self.map.object_hits();
            cells.extend((0..obj.len()).filter(|&k| {
                obj[k] == 1 && hits[k] >= self.config.min_object_frames && self.blacklist[k] == 0
            }));
            target = (!cells.is_empty()).then_some(Target::Object);
        }
        self.cells = cells;
        target
    }

    fn decide(&mut self) -> Action {
        if self.steps <= self.config.panorama_turns {
            return Action::TurnLeft;
        }
        for _attempt in 0..4 {
            let Some(target) = self.choose_target() else {
                self.stop_reason = Some("nothing_left_to_explore");
                return Action::Stop;
            };
            let mut cells = std::mem::take(&mut self.cells);
            let radius = match target {
                Target::Object => self.config.object_radius_m,
                Target::Receptacle => self.config.receptacle_radius_m,
                Target::Frontier => 0.0,
            };
            let mut plan = self.plan_to(&cells, radius);
            if plan.no_path && target == Target::Object {
                plan = self.plan_to(&cells, self.config.object_far_radius_m);
            }
            if plan.no_path && target == Target::Frontier && self.polo.is_some() {
                // PoLo's cluster cannot be reached: the nearest reachable frontier (FBE's).
                self.map.frontier(&mut cells);
                cells.retain(|&k| self.blacklist[k] == 0);
                plan = self.plan_to(&cells, 0.0);
            }
            self.last_target = Some(match target {
                Target::Object => "object",
                Target::Receptacle => "receptacle",
                Target::Frontier => "frontier",
            });
            self.last_plan = Some(plan);
            let failing =
                self.config.blacklist_failing_goals && self.failing() && target != Target::Object;
            let action = if plan.no_path || failing {
                None
            } else if target == Target::Object
                && (plan.reached
                    || plan.distance_m <= self.config.reach_tolerance_m
                    || self.final_approach
                    || self.blocked_near(&cells))
            {
                self.final_approach = true;
                Some(self.face_and_stop(&cells))
            } else if plan.reached {
                // A reached receptacle or frontier is marked by the map itself (been-close,
                // explored) on the next update; turn to look meanwhile.
                Some(Action::TurnLeft)
            } else {
                Some(plan.action)
            };
            if let Some(a) = action {
                self.cells = cells;
                return a;
            }
            if !self.config.blacklist_failing_goals {
                self.stop_reason = Some(if target == Target::Frontier {
                    "no_reachable_frontier"
                } else {
                    "no_path_to_goal"
                });
                self.cells = cells;
                return Action::Stop;
            }
            self.blacklist_nearest(&cells);
            let here = self.map.agent_cell();
            self.loop_mark = (here, self.map.visits()[here]);
            if plan.no_path {
                // Nothing of this target is reachable: blacklist all of it.
                for &k in &cells {
                    self.blacklist[k] = 1;
                }
            }
            self.trail.clear();
            self.cells = cells;
        }
        self.stop_reason = Some("all_goals_failing");
        Action::Stop
    }

    /// Whether the last forward move was blocked within `blocked_near_object_m` of `cells`.
    fn blocked_near(&self, cells: &[usize]) -> bool {
        if !self.blocked {
            return false;
        }
        let g = self.map.geometry();
        let p = self.map.pose();
        let here = Vec2::new(p.x, p.y);
        let r2 = self.config.blocked_near_object_m.powi(2);
        cells
            .iter()
            .any(|&k| (g.center(k / g.cols, k % g.cols) - here).length_squared() <= r2)
    }

    /// Turns to face the object; stops once facing it with the object in view (after up to four
    /// turns either side looking for it when the map's direction shows nothing).
    fn face_and_stop(&mut self, cells: &[usize]) -> Action {
        let err = heading_error_to(&self.map, cells).unwrap_or(0.0);
        let facing = err.abs() < self.config.stop_facing_deg.to_radians();
        if (facing && self.target_visible) || self.search_turns >= 4 {
            self.stop_reason = Some("stopped_at_target");
            Action::Stop
        } else if facing {
            self.search_turns += 1;
            if self.search_turns % 2 == 1 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            }
        } else if err > 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    }

    fn set_distribution(&mut self, chosen: Action) {
        let mut p = [0.05f32; 4];
        if chosen == Action::Stop {
            p[Action::Stop.index()] = 0.85;
        } else {
            p[Action::Stop.index()] = 0.0;
            p[chosen.index()] = 0.75;
            let runner_up = match chosen {
                Action::MoveForward => match heading_error_to(&self.map, &self.cells) {
                    Some(e) if e < 0.0 => Action::TurnRight,
                    _ => Action::TurnLeft,
                },
                _ => Action::MoveForward,
            };
            p[runner_up.index()] = 0.15;
            let other = Action::ALL
                .into_iter()
                .find(|a| *a != chosen && *a != runner_up && *a != Action::Stop)
                .unwrap_or(Action::TurnLeft);
            p[other.index()] = 0.1;
        }
        self.distribution = p;
    }
}

impl Agent for RuleAgent {
    fn confirmed_target_distance(&self) -> Option<f32> {
        let reach = (self.config.on_receptacle_m / self.config.map.cell_m).round() as usize;
        let mut cells = Vec::new();
        object_on_start_receptacle(&self.map, reach, self.config.min_object_frames, &mut cells);
        let g = self.map.geometry();
        let pose = self.map.pose();
        let here = glam::Vec2::new(pose.x, pose.y);
        cells
            .into_iter()
            .filter(|&k| self.blacklist[k] == 0)
            .map(|k| (g.center(k / g.cols, k % g.cols) - here).length())
            .min_by(f32::total_cmp)
    }

    fn semantic_map(&self) -> Option<&SemanticMap> {
        Some(&self.map)
    }

    fn reset(&mut self, goal: Goal) {
        self.map.reset();
        self.blacklist.fill(0);
        self.vocabulary = Some(Vocabulary::for_goal(goal));
        self.steps = 0;
        self.last_action = None;
        self.trail.clear();
        self.stop_reason = None;
        self.blocked = false;
        self.final_approach = false;
        self.target_visible = false;
        self.search_turns = 0;
        self.loop_mark = (usize::MAX, 0);
        if let Some(polo) = &mut self.polo {
            polo.reset(&goal);
        }
    }

    fn act(&mut self, percept: &Percept<'_>) -> Action {
        let vocabulary = self
            .vocabulary
            .get_or_insert_with(|| Vocabulary::for_goal(percept.observation.goal))
            .clone();
        if self
            .map
            .update(
                percept.observation,
                percept.detections,
                &vocabulary,
                self.last_action,
            )
            .is_err()
        {
            // A frame the map cannot use (wrong shape) is skipped rather than fatal.
            self.stop_reason = None;
        }
        let object = aprr_perception::Category::Object(percept.observation.goal.object);
        self.target_visible = percept
            .detections
            .items
            .iter()
            .any(|d| d.category == object);
        let p = Vec2::new(self.map.pose().x, self.map.pose().y);
        self.blocked = self.last_action == Some(Action::MoveForward)
            && self.trail.last().is_some_and(|q| (*q - p).length() < 0.2);
        self.trail.push(p);
        self.steps += 1;
        let action = self.decide();
        self.set_distribution(action);
        self.last_action = Some(action);
        action
    }

    fn executed(&mut self, action: Action) {
        self.last_action = Some(action);
    }

    fn action_distribution(&self) -> Option<[f32; 4]> {
        Some(self.distribution)
    }

    fn stop_reason(&self) -> Option<&'static str> {
        self.stop_reason
    }
}

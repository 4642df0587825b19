//! The fast-marching planner (home-robot's discrete planner, TASK.md section 5): fast marching from
//! the goal region over the obstacle map dilated by 3 cells (1 when replanning), a short-term
//! goal on the 5-cell ring around the agent, and a discrete action towards it (turn when the
//! heading error exceeds half the turn angle, else forward). Unexplored cells count as free.
//!
//! Planning runs on a window: the touched part of the map and the goals, at most the 480 x 480
//! local map around the agent. Buffers are reused between calls.

use crate::config::PlannerConfig;
use crate::lent_march::LentMarch;
use crate::semantic_map::{Channel, SemanticMap};
use crate::solve_inputs::SolveInputs;
use aprr_grid::{CutOffCheck, DilationCache, FastMarching, GridGeometry, Seed};
use aprr_types::{Action, wrap_angle};
use glam::Vec2;

/// Where to go: global map cells and the goal region's radius around them.
#[derive(Clone, Copy, Debug)]
pub struct GoalSpec<'a> {
    /// Goal cells (global map indices).
    pub cells: &'a [usize],
    /// The goal region: cells within this distance of a goal cell, metres (0.5 for objects).
    pub radius_m: f32,
}

/// The planner's answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plan {
    /// The action to take (STOP never: stopping is the agent's decision).
    pub action: Action,
    /// The agent is inside the goal region.
    pub reached: bool,
    /// No goal cell is reachable on the dilated map.
    pub no_path: bool,
    /// The short-term goal (global cell), when there is a path.
    pub short_term_goal: Option<usize>,
    /// Geodesic distance from the agent to the goal region on the dilated map (m).
    pub distance_m: f32,
}

/// Cells the search that proves an agent cut off from its goals may reach before the planner
/// leaves the question to the march: 465 of the 587 marches that left the agent unreached in
/// 40 val episodes of Rule* had a smaller pocket (docs/lab-notes.md, session 37); a search that
/// gives up costs a few per cent of a march.
const CUT_OFF_BUDGET: usize = 16384;

/// A reusable planner.
#[derive(Clone, Debug, Default)]
pub struct Planner {
    config: PlannerConfig,
    fmm: FastMarching,
    cut_off: CutOffCheck,
    window: [usize; 4],
    geometry: Option<GridGeometry>,
    passable: Vec<bool>,
    distance: Vec<f32>,
    seeds: Vec<Seed>,
    /// The window's obstacle and collision cells padded by the dilation radius.
    blocked: Vec<u8>,
    /// Its dilations (one per radius), reused while the mask repeats.
    dilation: DilationCache,
    is_goal: Vec<u8>,
    marked: Vec<bool>,
    /// Metres the march goes on beyond the agent's distance (0: it stops at the agent).
    field_margin_m: f32,
    /// What the distance field in `distance` was solved from.
    solved: SolveInputs,
    /// The last march is lent out ([`Planner::lend_march`]) and nothing was solved since.
    lent_out: bool,
    /// Fast-marching solves run from the seeds.
    solves: u64,
    /// Solves answered by going on with a lent march.
    resumed: u64,
}

impl Planner {
    /// A planner with `config`.
    pub fn new(config: PlannerConfig) -> Self {
        Self {
            config,
            ..Self::default()
        }
    }

    /// A planner whose distance field ([`last_field`](Self::last_field)) is final up to
    /// `margin_m` metres beyond the agent's distance (a plain planner stops marching at the
    /// agent, leaving cells as far as the agent unreached); plans are the same.
    pub fn with_field_margin(config: PlannerConfig, margin_m: f32) -> Self {
        Self {
            config,
            field_margin_m: margin_m,
            ..Self::default()
        }
    }

    /// The configuration.
    pub fn config(&self) -> &PlannerConfig {
        &self.config
    }

    /// The last distance field (m) and its window `[r0, c0, r1, c1]` in global cells. After a
    /// plan that found the agent cut off from its goals, the field is unreached everywhere.
    pub fn last_field(&self) -> (&[f32], [usize; 4]) {
        (&self.distance, self.window)
    }

    /// The path of the last plan from `start` (a global cell) downhill on the distance field to
    /// the goal region, as global cells (empty when `start` is outside the field).
    pub fn last_path(&self, start: usize, global_cols: usize) -> Vec<usize> {
        let Some(wg) = self.geometry else {
            return Vec::new();
        };
        let [r0, c0, r1, c1] = self.window;
        let (r, c) = (start / global_cols, start % global_cols);
        if r < r0 || r > r1 || c < c0 || c > c1 {
            return Vec::new();
        }
        let mut k = (r - r0) * wg.cols + (c - c0);
        let mut path = Vec::new();
        while self.distance[k].is_finite() && self.distance[k] > 0.0 && path.len() < wg.len() {
            path.push((k / wg.cols + r0) * global_cols + k % wg.cols + c0);
            let next =
                neighbors8(k, &wg).min_by(|&a, &b| self.distance[a].total_cmp(&self.distance[b]));
            match next {
                Some(n) if self.distance[n] < self.distance[k] => k = n,
                _ => break,
            }
        }
        path
    }

    /// Plans from the agent towards `goal` with obstacles dilated by `dilation` cells.
    pub fn plan(&mut self, map: &SemanticMap, goal: &GoalSpec<'_>, dilation: usize) -> Plan {
        let mut own = std::mem::take(&mut self.dilation);
        let plan = self.plan_with(map, goal, dilation, &mut own, None);
        self.dilation = own;
        plan
    }

    /// As [`Planner::plan`], dilating through `cache`, which planners of the same map may share
    /// (a policy's map-field planners dilate the same window at every step), and going on with
    /// `lent`, another planner's march on the same map, when it marched from this plan's inputs.
    /// The plan and the field are the same whichever cache and march are passed.
    pub fn plan_with(
        &mut self,
        map: &SemanticMap,
        goal: &GoalSpec<'_>,
        dilation: usize,
        cache: &mut DilationCache,
        lent: Option<&mut LentMarch>,
    ) -> Plan {
        let no_path = Plan {
            action: Action::TurnLeft,
            reached: false,
            no_path: true,
            short_term_goal: None,
            distance_m: f32::INFINITY,
        };
        let g = *map.geometry();
        let agent = map.agent_cell();
        self.reserve(map.config().local_cells + 2, dilation);
        cache.reserve(
            map.config().local_cells + 2,
            map.config().local_cells + 2,
            dilation,
        );
        self.window = window(map, goal.cells, map.config().local_cells);
        let [r0, c0, r1, c1] = self.window;
        let wg = GridGeometry {
            origin: g.origin + Vec2::new(c0 as f32, r0 as f32) * g.cell,
            cell: g.cell,
            rows: r1 - r0 + 1,
            cols: c1 - c0 + 1,
        };
        self.geometry = Some(wg);
        self.dilate(map, dilation, cache);
        let to_local = |k: usize| {
            let (r, c) = (k / g.cols, k % g.cols);
            (r >= r0 && r <= r1 && c >= c0 && c <= c1).then(|| (r - r0) * wg.cols + (c - c0))
        };
        let Some(agent_local) = to_local(agent) else {
            return no_path;
        };
        self.clear_around(agent_local, &wg);
        self.seed_goals(goal, &g, &wg, &to_local);
        if self.seeds.is_empty() {
            return no_path;
        }
        self.solve(&wg, agent_local, lent);
        let d = self.distance[agent_local];
        if !d.is_finite() {
            return no_path;
        }
        if d <= 0.0 {
            return Plan {
                action: Action::TurnLeft,
                reached: true,
                no_path: false,
                short_term_goal: Some(agent),
                distance_m: 0.0,
            };
        }
        let stg = self.short_term_goal(agent_local, &wg);
        let (sr, sc) = (stg / wg.cols, stg % wg.cols);
        let target = wg.center(sr, sc);
        let pose = map.pose();
        let err = wrap_angle((target - Vec2::new(pose.x, pose.y)).to_angle() - pose.yaw);
        let half_turn = 0.5 * self.config.turn_deg.to_radians();
        let action = if err > half_turn {
            Action::TurnLeft
        } else if err < -half_turn {
            Action::TurnRight
        } else {
            Action::MoveForward
        };
        Plan {
            action,
            reached: false,
            no_path: false,
            short_term_goal: Some((sr + r0) * g.cols + sc + c0),
            distance_m: d,
        }
    }

    /// The distance field from the seeds to the agent (and the margin beyond it), reused when
    /// the last solve had the same inputs, or gone on with from `lent` when it marched from
    /// them; unreached everywhere, without a march, when a short search proves the agent cut off
    /// from every seed (the march would have covered the seeds' whole region to leave the agent
    /// unreached: the plan is the same).
    fn solve(&mut self, wg: &GridGeometry, agent_local: usize, lent: Option<&mut LentMarch>) {
        let dims = (wg.rows, wg.cols, wg.cell.to_bits());
        if self
            .solved
            .matches(dims, &self.passable, &self.seeds, agent_local)
        {
            return;
        }
        self.lent_out = false;
        if let Some(lent) = lent
            && lent
                .inputs
                .matches(dims, &self.passable, &self.seeds, agent_local)
            && lent
                .fmm
                .resume_beyond(wg, agent_local, self.field_margin_m, &mut self.distance)
        {
            let marched = false;
            self.solved
                .record(dims, &self.passable, &self.seeds, agent_local, marched);
            self.resumed += 1;
            return;
        }
        let seeds = self.seeds.iter().map(|s| s.cell);
        if self
            .cut_off
            .cut_off(wg, &self.passable, seeds, agent_local, CUT_OFF_BUDGET)
        {
            self.distance.clear();
            self.distance.resize(wg.len(), f32::INFINITY);
            self.solved.valid = false;
            return;
        }
        self.fmm.solve_until_beyond(
            wg,
            &self.passable,
            &self.seeds,
            agent_local,
            self.field_margin_m,
            &mut self.distance,
        );
        let marched = true;
        self.solved
            .record(dims, &self.passable, &self.seeds, agent_local, marched);
        self.solves += 1;
    }

    /// Fast-marching solves run from the seeds so far (plans that reused the last field, went on
    /// with a lent march, or found the agent cut off without a march, are not counted).
    pub fn solves(&self) -> u64 {
        self.solves
    }

    /// Solves answered by going on with a lent march ([`Planner::plan_with`]).
    pub fn resumed(&self) -> u64 {
        self.resumed
    }

    /// Lends the last march (the solver, paused where the last plan's march stopped, and its
    /// inputs) to another planner of the same map, or `None` when the last field did not come
    /// from this planner's own march. Until it is given back
    /// ([`take_back_march`](Self::take_back_march)) this planner cannot reuse its last field.
    pub fn lend_march(&mut self) -> Option<LentMarch> {
        if !(self.solved.valid && self.solved.marched) {
            return None;
        }
        self.lent_out = true;
        Some(LentMarch {
            fmm: std::mem::take(&mut self.fmm),
            inputs: std::mem::take(&mut self.solved),
        })
    }

    /// Takes back a march lent by [`lend_march`](Self::lend_march): the borrower may have gone
    /// on with it, which leaves it a march of the same inputs. A march this planner has solved
    /// past since is dropped.
    pub fn take_back_march(&mut self, lent: LentMarch) {
        if self.lent_out {
            self.fmm = lent.fmm;
            self.solved = lent.inputs;
            self.lent_out = false;
        }
    }

    /// Sizes every buffer for windows up to `side` x `side` and dilations up to `d` once, so
    /// planning allocates nothing.
    fn reserve(&mut self, side: usize, d: usize) {
        let n = side * side;
        for v in [&mut self.passable, &mut self.marked] {
            v.reserve(n.saturating_sub(v.len()));
        }
        self.distance.reserve(n.saturating_sub(self.distance.len()));
        self.is_goal.reserve(n.saturating_sub(self.is_goal.len()));
        let with_margin = (side + 2 * d) * (side + 2 * d);
        self.blocked
            .reserve(with_margin.saturating_sub(self.blocked.len()));
        self.seeds.reserve(n.saturating_sub(self.seeds.len()));
        let solved = &mut self.solved;
        solved
            .passable
            .reserve(n.saturating_sub(solved.passable.len()));
        solved.seeds.reserve(n.saturating_sub(solved.seeds.len()));
        self.fmm.reserve(side, side);
        self.cut_off.reserve(n, CUT_OFF_BUDGET);
    }

    /// `passable` = not within `d` cells (a disk) of an obstacle or a collision mark. Cells
    /// beyond the map's edge count as free.
    fn dilate(&mut self, map: &SemanticMap, d: usize, cache: &mut DilationCache) {
        let g = map.geometry();
        let (obstacle, collisions) = (map.layer(Channel::Obstacle), map.collisions());
        let [r0, c0, r1, c1] = self.window;
        let (rows, cols) = (r1 - r0 + 1, c1 - c0 + 1);
        let pcols = cols + 2 * d;
        self.blocked.clear();
        self.blocked.resize((rows + 2 * d) * pcols, 0);
        // The window widened by d on every side, clipped to the map.
        let (er0, ec0) = (r0.saturating_sub(d), c0.saturating_sub(d));
        let (er1, ec1) = ((r1 + d).min(g.rows - 1), (c1 + d).min(g.cols - 1));
        for r in er0..=er1 {
            let src = g.index(r, ec0)..=g.index(r, ec1);
            let at = (r + d - r0) * pcols + ec0 + d - c0;
            let out = &mut self.blocked[at..at + ec1 - ec0 + 1];
            for ((o, &a), &b) in out
                .iter_mut()
                .zip(&obstacle[src.clone()])
                .zip(&collisions[src])
            {
                *o = a | b;
            }
        }
        cache.free_cells(&self.blocked, rows, cols, d, &mut self.passable);
    }

    fn clear_around(&mut self, agent_local: usize, wg: &GridGeometry) {
        let k = self.config.clear_around_agent_cells as i64;
        let (ar, ac) = (
            (agent_local / wg.cols) as i64,
            (agent_local % wg.cols) as i64,
        );
        for r in (ar - k).max(0)..=(ar + k).min(wg.rows as i64 - 1) {
            for c in (ac - k).max(0)..=(ac + k).min(wg.cols as i64 - 1) {
                self.passable[r as usize * wg.cols + c as usize] = true;
            }
        }
    }

    /// Seeds the passable cells of the goal region at distance 0. Interior goal cells add
    /// nothing to the region, so only goal cells on the goal set's boundary stamp disks. Works
    /// from the goal list, not a scan of the window; `is_goal` and `marked` are all-false
    /// between calls (the cells set here are cleared again before returning).
    fn seed_goals(
        &mut self,
        goal: &GoalSpec<'_>,
        g: &GridGeometry,
        wg: &GridGeometry,
        to_local: &dyn Fn(usize) -> Option<usize>,
    ) {
        self.seeds.clear();
        self.marked.resize(wg.len(), false);
        self.is_goal.resize(wg.len(), 0);
        let r = (goal.radius_m / g.cell).round() as i64;
        let local = || goal.cells.iter().filter_map(|&k| to_local(k));
        for l in local() {
            self.is_goal[l] = 1;
        }
        for l in local() {
            let interior =
                wg.neighbors4(l).count() == 4 && wg.neighbors4(l).all(|n| self.is_goal[n] == 1);
            if !(interior && r > 0) {
                self.stamp_seeds(l, r, wg);
            }
        }
        for l in local() {
            self.is_goal[l] = 0;
        }
        for s in &self.seeds {
            self.marked[s.cell] = false;
        }
    }

    /// Seeds the passable, not yet seeded cells of the disk of radius `r` cells around `l`.
    fn stamp_seeds(&mut self, l: usize, r: i64, wg: &GridGeometry) {
        let (lr, lc) = ((l / wg.cols) as i64, (l % wg.cols) as i64);
        for rr in (lr - r).max(0)..=(lr + r).min(wg.rows as i64 - 1) {
            for cc in (lc - r).max(0)..=(lc + r).min(wg.cols as i64 - 1) {
                if (rr - lr).pow(2) + (cc - lc).pow(2) > r * r {
                    continue;
                }
                let m = rr as usize * wg.cols + cc as usize;
                if self.passable[m] && !self.marked[m] {
                    self.marked[m] = true;
                    self.seeds.push(Seed {
                        cell: m,
                        distance: 0.0,
                    });
                }
            }
        }
    }

    /// The cell within the step ring around the agent with the smallest distance (ties: lowest index).
    fn short_term_goal(&self, agent_local: usize, wg: &GridGeometry) -> usize {
        let k = self.config.step_ring_cells as i64;
        let (ar, ac) = (
            (agent_local / wg.cols) as i64,
            (agent_local % wg.cols) as i64,
        );
        let mut best = (self.distance[agent_local], agent_local);
        for r in (ar - k).max(0)..=(ar + k).min(wg.rows as i64 - 1) {
            for c in (ac - k).max(0)..=(ac + k).min(wg.cols as i64 - 1) {
                if (r - ar).pow(2) + (c - ac).pow(2) > k * k {
                    continue;
                }
                let m = r as usize * wg.cols + c as usize;
                if self.distance[m] < best.0 {
                    best = (self.distance[m], m);
                }
            }
        }
        best.1
    }
}

/// The planning window: the map's touched area, the agent and the goal cells, grown by 5 cells,
/// within the `local` x `local` square around the agent.
fn window(map: &SemanticMap, goals: &[usize], local: usize) -> [usize; 4] {
    let g = map.geometry();
    let [mut r0, mut c0, mut r1, mut c1] = map.bbox();
    let a = map.agent_cell();
    let (ar, ac) = (a / g.cols, a % g.cols);
    for &k in goals.iter().chain([&a]) {
        let (r, c) = (k / g.cols, k % g.cols);
        (r0, c0, r1, c1) = (r0.min(r), c0.min(c), r1.max(r), c1.max(c));
    }
    let half = local / 2;
    let (lr0, lc0) = (ar.saturating_sub(half), ac.saturating_sub(half));
    let (lr1, lc1) = ((ar + half).min(g.rows - 1), (ac + half).min(g.cols - 1));
    [
        r0.saturating_sub(5).max(lr0),
        c0.saturating_sub(5).max(lc0),
        (r1 + 5).min(lr1),
        (c1 + 5).min(lc1),
    ]
}

fn neighbors8(k: usize, g: &GridGeometry) -> impl Iterator<Item = usize> + '_ {
    let (r, c) = ((k / g.cols) as i64, (k % g.cols) as i64);
    (-1i64..=1)
        .flat_map(move |dr| (-1i64..=1).map(move |dc| (r + dr, c + dc)))
        .filter_map(move |(rr, cc)| {
            let inside = rr >= 0
                && cc >= 0
                && rr < g.rows as i64
                && cc < g.cols as i64
                && (rr, cc) != (r, c);
            inside.then(|| rr as usize * g.cols + cc as usize)
        })
}

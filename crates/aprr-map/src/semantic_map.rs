//! The 2D semantic map (TASK.md section 5, home-robot's defaults): depth points projected into a
//! 960 x 960 global grid of 5 cm cells in the episode-start frame; channels obstacle, explored,
//! visited, been-close and the semantic object / start receptacle / goal receptacle / others;
//! the visit frequency F (Eq. 3) and path density D (Eq. 4, window 2 tau + 1).
//!
//! All buffers are allocated at construction (and the ray table on the first frame of a
//! resolution): `update` allocates nothing.

use crate::config::MapConfig;
use crate::ego_crop::{EgoCrop, EgoSamples};
use crate::error::{MapError, MapResult};
use aprr_grid::{GridGeometry, push_cells_where};
use aprr_perception::{Detections, GoalRole, Vocabulary};
use aprr_types::{Action, Observation, Pose2};
use glam::{Vec2, Vec3};

/// A map channel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Obstacle points (10 cm .. camera height + 1 cm) and collision marks.
    Obstacle = 0,
    /// Projected points and the 50 cm disk around the agent.
    Explored = 1,
    /// The agent's trail.
    Visited = 2,
    /// Cells within 1 m of a past agent position.
    BeenClose = 3,
    /// Detected target object.
    Object = 4,
    /// Detected start receptacle.
    StartReceptacle = 5,
    /// Detected goal receptacle.
    GoalReceptacle = 6,
    /// Other detected receptacles.
    Other = 7,
}

impl Channel {
    /// All channels in index order.
    pub const ALL: [Channel; 8] = [
        Channel::Obstacle,
        Channel::Explored,
        Channel::Visited,
        Channel::BeenClose,
        Channel::Object,
        Channel::StartReceptacle,
        Channel::GoalReceptacle,
        Channel::Other,
    ];

    fn of_role(role: GoalRole) -> Channel {
        match role {
            GoalRole::Object => Channel::Object,
            GoalRole::StartReceptacle => Channel::StartReceptacle,
            GoalRole::GoalReceptacle => Channel::GoalReceptacle,
            GoalRole::Other => Channel::Other,
        }
    }
}

/// A depth point of the subsampled grid: the full-resolution pixel it reads, and its ray in the
/// agent frame (x forward, y left, z up) scaled so that z-depth 1 m is one ray length.
#[derive(Clone, Copy, Debug)]
struct RayPoint {
    pixel: u32,
    ray: Vec3,
}

/// The agent's semantic map of one episode.
#[derive(Clone, Debug)]
pub struct SemanticMap {
    config: MapConfig,
    geometry: GridGeometry,
    layers: Vec<Vec<u8>>,
    /// Cells marked by collisions, kept apart from seen obstacles so that an agent can forget
    /// them when they close a doorway (`clear_collisions`).
    collisions: Vec<u8>,
    /// Cells set in `collisions`.
    collision_marks: u32,
    /// Frames in which the target object was projected into each cell.
    object_hits: Vec<u8>,
    /// The last frame (1-based) that counted in `object_hits` for each cell.
    object_frame: Vec<u32>,
    /// The receptacle category last projected into each cell, as 1 + its index (0: none).
    receptacle_category: Vec<u8>,
    visits: Vec<u16>,
    density: Vec<u16>,
    pose: Pose2,
    prev_pose: Option<Pose2>,
    /// Rows and columns touched so far, `[r0, c0, r1, c1]` inclusive.
    bbox: [usize; 4],
    ray_key: (usize, usize),
    rays: Vec<RayPoint>,
    /// Subsampled-grid index of each full-resolution pixel that is a lattice point, else `u32::MAX`.
    lattice: Vec<u32>,
    depth: Vec<f32>,
    filtered: Vec<f32>,
    scratch_depths: Vec<f32>,
    explored_disk: Vec<(i32, i32)>,
    close_disk: Vec<(i32, i32)>,
    steps: u32,
}

impl SemanticMap {
    /// An empty map; the agent starts at the centre of the global map.
    pub fn new(config: MapConfig) -> MapResult<Self> {
        config.validate()?;
        let n = config.global_cells;
        let half = n as f32 * config.cell_m / 2.0;
        let geometry = GridGeometry {
            origin: Vec2::splat(-half),
            cell: config.cell_m,
            rows: n,
            cols: n,
        };
        let disk = |r_m: f32| {
            let r = (r_m / config.cell_m).round() as i32;
            let mut v = Vec::new();
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx * dx + dy * dy <= r * r {
                        v.push((dy, dx));
                    }
                }
            }
            v
        };
        Ok(Self {
            explored_disk: disk(config.explored_radius_m),
            close_disk: disk(config.been_close_radius_m),
            layers: vec![vec![0; n * n]; Channel::ALL.len()],
            collisions: vec![0; n * n],
            collision_marks: 0,
            object_hits: vec![0; n * n],
            object_frame: vec![0; n * n],
            receptacle_category: vec![0; n * n],
            visits: vec![0; n * n],
            density: vec![0; n * n],
            geometry,
            pose: Pose2::default(),
            prev_pose: None,
            bbox: [n / 2, n / 2, n / 2, n / 2],
            ray_key: (0, 0),
            rays: Vec::new(),
            lattice: Vec::new(),
            depth: Vec::new(),
            filtered: Vec::new(),
            scratch_depths: Vec::new(),
            steps: 0,
            config,
        })
    }

    /// Clears the map for a new episode, keeping its buffers.
    pub fn reset(&mut self) {
        for l in &mut self.layers {
            l.fill(0);
        }
        self.collisions.fill(0);
        self.collision_marks = 0;
        self.object_hits.fill(0);
        self.object_frame.fill(0);
        self.receptacle_category.fill(0);
        self.visits.fill(0);
        self.density.fill(0);
        self.pose = Pose2::default();
        self.prev_pose = None;
        let c = self.config.global_cells / 2;
        self.bbox = [c, c, c, c];
        self.steps = 0;
    }

    /// The configuration.
    pub fn config(&self) -> &MapConfig {
        &self.config
    }

    /// Placement of the global grid in the episode-start frame.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// One channel, `[rows, cols]` of 0/1.
    pub fn layer(&self, c: Channel) -> &[u8] {
        &self.layers[c as usize]
    }

    /// One channel for writing (hand-drawn maps in tests and tools).
    pub fn layer_mut(&mut self, c: Channel) -> &mut [u8] {
        &mut self.layers[c as usize]
    }

    /// Marks cells as touched so that frontier extraction and planning windows include them.
    pub fn touch_cell(&mut self, cell: usize) {
        let cols = self.geometry.cols;
        self.touch(cell / cols, cell % cols);
    }

    /// Visit frequency F (Eq. 3), `[rows, cols]`.
    pub fn visits(&self) -> &[u16] {
        &self.visits
    }

    /// Path density D (Eq. 4), `[rows, cols]`: visited cells in the (2 tau + 1)^2 window.
    pub fn density(&self) -> &[u16] {
        &self.density
    }

    /// The agent's pose in the map frame (from GPS and compass).
    pub fn pose(&self) -> Pose2 {
        self.pose
    }

    /// The agent's cell index.
    pub fn agent_cell(&self) -> usize {
        self.cell_index(Vec2::new(self.pose.x, self.pose.y))
            .unwrap_or(0)
    }

    /// Updates processed so far.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Touched rows and columns `[r0, c0, r1, c1]` (inclusive).
    pub fn bbox(&self) -> [usize; 4] {
        self.bbox
    }

    /// Cell index of a map-frame point, if inside the map.
    pub fn cell_index(&self, p: Vec2) -> Option<usize> {
        self.geometry
            .cell_of(p)
            .map(|(r, c)| self.geometry.index(r, c))
    }

    fn touch(&mut self, r: usize, c: usize) {
        let b = &mut self.bbox;
        *b = [b[0].min(r), b[1].min(c), b[2].max(r), b[3].max(c)];
    }

    /// Integrates one observation and its detections. `last_action` is the action that led to it
    /// (a MOVE_FORWARD that moved under 0.20 m marks the cells 0.20-0.30 m ahead as obstacle).
    pub fn update(
        &mut self,
        obs: &Observation,
        detections: &Detections,
        vocabulary: &Vocabulary,
        last_action: Option<Action>,
    ) -> MapResult<()> {
        let (h, w) = (obs.depth.height, obs.depth.width);
        if h == 0 || w == 0 || obs.depth.data.len() != h * w {
            return Err(MapError::Observation(format!(
                "depth is {h}x{w} with {} values, expected H*W > 0",
                obs.depth.data.len()
            )));
        }
        if detections
            .items
            .iter()
            .any(|d| d.mask.iter().any(|&p| p as usize >= h * w))
        {
            return Err(MapError::Observation(format!(
                "a detection mask has pixels outside the {h}x{w} frame"
            )));
        }
        self.pose = Pose2::new(obs.gps[0], obs.gps[1], obs.compass);
        if let (Some(Action::MoveForward), Some(prev)) = (last_action, self.prev_pose)
            && prev.distance(&self.pose) < 0.20
        {
            self.mark_collision(prev);
        }
        self.prepare_rays(h, w);
        self.filter_depth(&obs.depth.data);
        self.project_depth();
        self.project_detections(detections, vocabulary);
        self.mark_agent();
        self.prev_pose = Some(self.pose);
        self.steps += 1;
        Ok(())
    }

    /// Cells set in channel `c` (within the touched box, outside which nothing is set): the
    /// explored area and the start-receptacle cells seen, for APRR's rewards (Eq. 1, 6).
    pub fn count_cells(&self, c: Channel) -> usize {
        let [r0, c0, r1, c1] = self.bbox;
        if r0 > r1 || c0 > c1 {
            return 0;
        }
        let (layer, cols) = (self.layer(c), self.geometry.cols);
        (r0..=r1)
            .map(|r| {
                layer[r * cols + c0..=r * cols + c1]
                    .iter()
                    .filter(|&&v| v > 0)
                    .count()
            })
            .sum()
    }

    /// Cells marked as blocked by collisions, `[rows, cols]` of 0/1 (the planner treats them as
    /// obstacles).
    pub fn collisions(&self) -> &[u8] {
        &self.collisions
    }

    /// In how many frames the target object was seen in each cell, `[rows, cols]` (saturating
    /// at 255): agents can ignore one-frame detections, which is what false positives are.
    pub fn object_hits(&self) -> &[u8] {
        &self.object_hits
    }

    /// The receptacle category seen last in each cell, `[rows, cols]`, as 1 + its
    /// `ReceptacleCategory` index (0: none seen): what a location prior (PoLo) reads.
    pub fn receptacle_categories(&self) -> &[u8] {
        &self.receptacle_category
    }

    /// Whether any collision mark is set.
    pub fn has_collisions(&self) -> bool {
        self.collision_marks > 0
    }

    /// Forgets every collision mark.
    pub fn clear_collisions(&mut self) {
        if self.collision_marks > 0 {
            self.collisions.fill(0);
            self.collision_marks = 0;
        }
    }

    /// Marks cells 0.20-0.30 m ahead of `pose`, 0.30 m wide, as blocked (TASK.md section 5).
    pub fn mark_collision(&mut self, pose: Pose2) {
        let (fwd, left) = (
            Vec2::from_angle(pose.yaw),
            Vec2::from_angle(pose.yaw + std::f32::consts::FRAC_PI_2),
        );
        let base = Vec2::new(pose.x, pose.y);
        let step = self.config.cell_m * 0.5;
        let mut a = 0.20;
        while a <= 0.30 + 1e-6 {
            let mut b = -0.15;
            while b <= 0.15 + 1e-6 {
                if let Some(i) = self.cell_index(base + fwd * a + left * b) {
                    self.collision_marks += u32::from(self.collisions[i] == 0);
                    self.collisions[i] = 1;
                }
                b += step;
            }
            a += step;
        }
    }

    /// Builds the ray table for an `h x w` frame subsampled to the configured depth grid.
    fn prepare_rays(&mut self, h: usize, w: usize) {
        if self.ray_key == (h, w) {
            return;
        }
        self.ray_key = (h, w);
        let (rows, cols) = (self.config.depth_rows.min(h), self.config.depth_cols.min(w));
        let cam = &self.config.camera;
        let f = (w as f32 / 2.0) / (cam.hfov_deg.to_radians() / 2.0).tan();
        let (st, ct) = cam.tilt_deg.to_radians().sin_cos();
        // Camera axes in the agent frame (x forward, y left, z up).
        let (right, up, forward) = (
            Vec3::new(0.0, -1.0, 0.0),
            Vec3::new(-st, 0.0, ct),
            Vec3::new(ct, 0.0, st),
        );
        self.rays.clear();
        self.lattice.clear();
        self.lattice.resize(h * w, u32::MAX);
        for rs in 0..rows {
            let r = ((rs as f32 + 0.5) * h as f32 / rows as f32) as usize;
            for cs in 0..cols {
                let c = ((cs as f32 + 0.5) * w as f32 / cols as f32) as usize;
                let x = (c as f32 + 0.5 - w as f32 / 2.0) / f;
                let y = -(r as f32 + 0.5 - h as f32 / 2.0) / f;
                self.lattice[r * w + c] = self.rays.len() as u32;
                self.rays.push(RayPoint {
                    pixel: (r * w + c) as u32,
                    ray: right * x + up * y + forward,
                });
            }
        }
        self.depth.resize(self.rays.len(), 0.0);
        self.filtered.resize(self.rays.len(), 0.0);
        self.scratch_depths.reserve(self.rays.len());
    }

    /// Gathers the subsampled depth and applies the 3x3 median filter (removing isolated depth
    /// outliers; filtering the binary obstacle map instead would erase one-cell-thick walls).
    fn filter_depth(&mut self, depth: &[f32]) {
        for (d, p) in self.depth.iter_mut().zip(&self.rays) {
            *d = depth[p.pixel as usize];
        }
        let cols = self.config.depth_cols.min(self.ray_key.1);
        let rows = self.rays.len() / cols;
        if !self.config.median_filter || rows < 3 || cols < 3 {
            self.filtered.copy_from_slice(&self.depth);
            return;
        }
        self.filtered.copy_from_slice(&self.depth);
        for r in 1..rows - 1 {
            for c in 1..cols - 1 {
                let at = |dr: usize, dc: usize| self.depth[(r + dr - 1) * cols + c + dc - 1];
                let mut v = [
                    at(0, 0),
                    at(0, 1),
                    at(0, 2),
                    at(1, 0),
                    at(1, 1),
                    at(1, 2),
                    at(2, 0),
                    at(2, 1),
                    at(2, 2),
                ];
                self.filtered[r * cols + c] = median9(&mut v);
            }
        }
    }

    /// Map-frame position and height (m) of subsampled point `i` at depth `d`; `(s, c)` is the
    /// pose's `yaw.sin_cos()`, found once per frame by the caller.
    #[inline]
    fn point(&self, i: usize, d: f32, (s, c): (f32, f32)) -> (Vec2, f32) {
        let a = self.rays[i].ray * d;
        let p = Vec2::new(
            self.pose.x + c * a.x - s * a.y,
            self.pose.y + s * a.x + c * a.y,
        );
        (p, self.config.camera.height_m + a.z)
    }

    fn project_depth(&mut self) {
        let top = self.config.camera.height_m + self.config.obstacle_above_camera_m;
        let range = self.config.vision_range_cells as f32 * self.config.cell_m;
        let agent = Vec2::new(self.pose.x, self.pose.y);
        let turn = self.pose.yaw.sin_cos();
        for i in 0..self.rays.len() {
            let d = self.filtered[i];
            if d <= 0.0 || d > self.config.max_depth_m {
                continue;
            }
            let (p, z) = self.point(i, d, turn);
            if z >= top || (p - agent).length() > range {
                continue;
            }
            let Some((r, c)) = self.geometry.cell_of(p) else {
                continue;
            };
            let k = self.geometry.index(r, c);
            self.layers[Channel::Explored as usize][k] = 1;
            if z >= self.config.obstacle_min_m {
                self.layers[Channel::Obstacle as usize][k] = 1;
            }
            self.touch(r, c);
        }
    }

    /// Projects the detections' mask pixels with their raw depth (the median-filtered depth mixes
    /// the background in at object edges). Small-object masks keep only pixels within
    /// `OBJECT_DEPTH_BAND` of their median depth, so mask pixels that spill onto the background
    /// (a detector's boundary errors) do not smear the object across the map.
    fn project_detections(&mut self, detections: &Detections, vocabulary: &Vocabulary) {
        const OBJECT_DEPTH_BAND: f32 = 0.25;
        let mut depths = std::mem::take(&mut self.scratch_depths);
        let turn = self.pose.yaw.sin_cos();
        for det in &detections.items {
            let Some(role) = vocabulary.role(det.category) else {
                continue;
            };
            let layer = Channel::of_role(role) as usize;
            let receptacle = match det.category {
                aprr_perception::Category::Receptacle(r) => r.index() as u8 + 1,
                aprr_perception::Category::Object(_) => 0,
            };
            let valid = |d: f32| d > 0.0 && d <= self.config.max_depth_m;
            let band = if role == GoalRole::Object {
                depths.clear();
                depths.extend(det.mask.iter().filter_map(|&px| {
                    let i = self.lattice[px as usize];
                    (i != u32::MAX)
                        .then(|| self.depth[i as usize])
                        .filter(|&d| valid(d))
                }));
                if depths.is_empty() {
                    continue;
                }
                let mid = depths.len() / 2;
                let median = *depths.select_nth_unstable_by(mid, f32::total_cmp).1;
                Some((median - OBJECT_DEPTH_BAND, median + OBJECT_DEPTH_BAND))
            } else {
                None
            };
            for &px in &det.mask {
                let i = self.lattice[px as usize];
                if i == u32::MAX {
                    continue;
                }
                let d = self.depth[i as usize];
                if !valid(d) || band.is_some_and(|(lo, hi)| d < lo || d > hi) {
                    continue;
                }
                let (p, _) = self.point(i as usize, d, turn);
                if let Some(k) = self.cell_index(p) {
                    self.layers[layer][k] = 1;
                    if receptacle > 0 {
                        self.receptacle_category[k] = receptacle;
                    }
                    // Count each cell once per frame: in how many frames the target was seen there.
                    if role == GoalRole::Object && self.object_frame[k] != self.steps + 1 {
                        self.object_frame[k] = self.steps + 1;
                        self.object_hits[k] = self.object_hits[k].saturating_add(1);
                    }
                }
            }
        }
        self.scratch_depths = depths;
    }

    /// Explored and been-close disks, the visited trail, F and D.
    fn mark_agent(&mut self) {
        let g = self.geometry;
        let Some((ar, ac)) = g.cell_of(Vec2::new(self.pose.x, self.pose.y)) else {
            return;
        };
        for (disk, layer) in [
            (&self.explored_disk, Channel::Explored),
            (&self.close_disk, Channel::BeenClose),
        ] {
            for &(dy, dx) in disk.iter() {
                let (r, c) = (ar as i32 + dy, ac as i32 + dx);
                if r >= 0 && c >= 0 && (r as usize) < g.rows && (c as usize) < g.cols {
                    self.layers[layer as usize][g.index(r as usize, c as usize)] = 1;
                }
            }
        }
        let radius = self.close_disk.iter().map(|d| d.0).max().unwrap_or(0) as usize;
        self.touch(ar.saturating_sub(radius), ac.saturating_sub(radius));
        self.touch((ar + radius).min(g.rows - 1), (ac + radius).min(g.cols - 1));
        let from = self
            .prev_pose
            .and_then(|p| g.cell_of(Vec2::new(p.x, p.y)))
            .unwrap_or((ar, ac));
        for (r, c) in line_cells(from, (ar, ac)) {
            self.layers[Channel::Visited as usize][g.index(r, c)] = 1;
        }
        self.record_visit(g.index(ar, ac));
    }

    /// Counts one visit of `cell` in F (Eq. 3) and, on its first visit, in D (Eq. 4) of every
    /// cell whose window holds it. Every map update records the agent's cell.
    pub fn record_visit(&mut self, cell: usize) {
        let g = self.geometry;
        let (ar, ac) = (cell / g.cols, cell % g.cols);
        if self.visits[cell] == 0 {
            let t = self.config.density_tau as i64;
            for r in (ar as i64 - t).max(0)..=(ar as i64 + t).min(g.rows as i64 - 1) {
                for c in (ac as i64 - t).max(0)..=(ac as i64 + t).min(g.cols as i64 - 1) {
                    let j = g.index(r as usize, c as usize);
                    self.density[j] = self.density[j].saturating_add(1);
                }
            }
        }
        self.visits[cell] = self.visits[cell].saturating_add(1);
    }

    /// Frontier cells: explored, not obstacle, with an unexplored 4-neighbour; appended to `out`
    /// (cleared first) in index order.
    pub fn frontier(&self, out: &mut Vec<usize>) {
        out.clear();
        let g = &self.geometry;
        let (explored, obstacle) = (self.layer(Channel::Explored), self.layer(Channel::Obstacle));
        let [r0, c0, r1, c1] = self.bbox;
        let (cs, ce) = (c0.max(1), c1.min(g.cols - 2));
        if cs > ce {
            return;
        }
        let len = ce - cs + 1;
        for r in r0.max(1)..=r1.min(g.rows - 2) {
            let k = g.index(r, cs);
            let run = |at: usize| &explored[at..at + len];
            let (e, left, right) = (run(k), run(k - 1), run(k + 1));
            let (up, down) = (run(k - g.cols), run(k + g.cols));
            let o = &obstacle[k..k + len];
            push_cells_where(k, len, out, |i| {
                (e[i] == 1)
                    & (o[i] == 0)
                    & ((left[i] == 0) | (right[i] == 0) | (up[i] == 0) | (down[i] == 0))
            });
        }
    }

    /// Max-pools `channel` of the global map by `factor` into `out`, `[rows / factor, cols / factor]`.
    pub fn downsample_into(&self, channel: Channel, factor: usize, out: &mut Vec<f32>) {
        let g = &self.geometry;
        let (rows, cols) = (g.rows / factor, g.cols / factor);
        out.clear();
        out.resize(rows * cols, 0.0);
        let layer = self.layer(channel);
        let [r0, c0, r1, c1] = self.bbox;
        for r in r0..=r1.min(rows * factor - 1) {
            for c in c0..=c1.min(cols * factor - 1) {
                if layer[g.index(r, c)] != 0 {
                    out[(r / factor) * cols + c / factor] = 1.0;
                }
            }
        }
    }

    /// The `size x size` crop of `channel` centred on the agent into `out` (0 outside the map).
    pub fn local_crop_into(&self, channel: Channel, size: usize, out: &mut Vec<f32>) {
        let g = &self.geometry;
        out.clear();
        out.resize(size * size, 0.0);
        let a = self.agent_cell();
        let (ar, ac) = ((a / g.cols) as i64, (a % g.cols) as i64);
        let half = (size / 2) as i64;
        let layer = self.layer(channel);
        for i in 0..size as i64 {
            let r = ar - half + i;
            if r < 0 || r >= g.rows as i64 {
                continue;
            }
            for j in 0..size as i64 {
                let c = ac - half + j;
                if c >= 0 && c < g.cols as i64 {
                    out[(i * size as i64 + j) as usize] =
                        layer[g.index(r as usize, c as usize)] as f32;
                }
            }
        }
    }

    /// A `size` x `size` crop of `channel` in the agent's frame, heading up: output cell (i, j)
    /// averages `samples` x `samples` evenly spaced points of the square of `cell_m` metres whose
    /// centre lies `(size / 2 - i - 0.5) * cell_m` ahead of the agent and `(size / 2 - j - 0.5) *
    /// cell_m` to its left (row 0 is farthest ahead, column 0 farthest left). Points outside the
    /// map count 0. Layer values are 0 / 1, so each output is the fraction of points set.
    pub fn egocentric_crop_into(&self, channel: Channel, crop: EgoCrop, out: &mut Vec<f32>) {
        EgoSamples::of(self, crop).crop_layer_into(self.layer(channel), out);
    }

    /// The heading-up crop of [`egocentric_crop_into`](Self::egocentric_crop_into) of any
    /// per-cell value: `value(Some(global cell))` at points on the map, `value(None)` outside it;
    /// each output cell is the mean over its sample points. To crop several values at one pose,
    /// find the sample cells once ([`EgoSamples`]) and crop from them.
    pub fn egocentric_sample_into(
        &self,
        crop: EgoCrop,
        out: &mut Vec<f32>,
        value: impl Fn(Option<usize>) -> f32,
    ) {
        EgoSamples::of(self, crop).crop_into(out, value);
    }
}

/// Cells of the straight line between two cells (Bresenham), both ends included.
fn line_cells(a: (usize, usize), b: (usize, usize)) -> impl Iterator<Item = (usize, usize)> {
    let (mut r, mut c) = (a.0 as i64, a.1 as i64);
    let (r1, c1) = (b.0 as i64, b.1 as i64);
    let (dr, dc) = ((r1 - r).abs(), -(c1 - c).abs());
    let (sr, sc) = (if r < r1 { 1 } else { -1 }, if c < c1 { 1 } else { -1 });
    let mut err = dr + dc;
    let mut done = false;
    std::iter::from_fn(move || {
        if done {
            return None;
        }
        let out = (r as usize, c as usize);
        if r == r1 && c == c1 {
            done = true;
        } else {
            let e2 = 2 * err;
            if e2 >= dc {
                err += dc;
                r += sr;
            }
            if e2 <= dr {
                err += dr;
                c += sc;
            }
        }
        Some(out)
    })
}

/// Median of nine values by a 19-exchange network (Paeth / Devillard's opt_med9).
#[inline(always)]
#[rustfmt::skip]
fn median9(p: &mut [f32; 9]) -> f32 {
    let mut s = |a: usize, b: usize| {
        if p[a] > p[b] {
            p.swap(a, b);
        }
    };
    s(1, 2); s(4, 5); s(7, 8); s(0, 1); s(3, 4); s(6, 7); s(1, 2); s(4, 5); s(7, 8);
    s(0, 3); s(5, 8); s(4, 7); s(3, 6); s(1, 4); s(2, 5); s(4, 7); s(4, 2); s(6, 4); s(4, 2);
    p[4]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_nine_matches_sorting() {
        let mut state = 12345u32;
        for _ in 0..1000 {
            let mut v = [0.0f32; 9];
            for x in &mut v {
                state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                *x = (state >> 16) as f32;
            }
            let mut sorted = v;
            sorted.sort_by(f32::total_cmp);
            assert_eq!(median9(&mut v), sorted[4]);
        }
    }

    #[test]
    fn egocentric_crops_put_what_is_ahead_at_the_top() {
        let mut map = SemanticMap::new(MapConfig::default()).unwrap();
        let mark = map.cell_index(Vec2::new(0.125, 1.125)).unwrap();
        map.layers[Channel::Obstacle as usize][mark] = 1;
        let crop = EgoCrop {
            size: 16,
            cell_m: 0.25,
            samples: 1,
        };
        let mut out = Vec::new();
        // Facing +y: the mark is 1.125 m ahead, 0.125 m to the right (row 3, column 8).
        map.pose = Pose2::new(0.0, 0.0, std::f32::consts::FRAC_PI_2);
        map.egocentric_crop_into(Channel::Obstacle, crop, &mut out);
        assert_eq!(out[3 * 16 + 8], 1.0);
        assert_eq!(out.iter().sum::<f32>(), 1.0);
        // Facing +x: 0.125 m ahead, 1.125 m to the left (row 7, column 3).
        map.pose = Pose2::new(0.0, 0.0, 0.0);
        map.egocentric_crop_into(Channel::Obstacle, crop, &mut out);
        assert_eq!(out[7 * 16 + 3], 1.0);
        assert_eq!(out.iter().sum::<f32>(), 1.0);
        // Four samples per cell: the mark's map cell is 5 cm, so it holds one of them at most.
        let fine = EgoCrop { samples: 2, ..crop };
        map.egocentric_crop_into(Channel::Obstacle, fine, &mut out);
        assert!(out.iter().sum::<f32>() <= 0.25);
    }

    #[test]
    fn lines_include_both_ends() {
        let cells: Vec<_> = line_cells((0, 0), (2, 4)).collect();
        assert_eq!(cells.first(), Some(&(0, 0)));
        assert_eq!(cells.last(), Some(&(2, 4)));
        assert_eq!(cells.len(), 5);
    }
}

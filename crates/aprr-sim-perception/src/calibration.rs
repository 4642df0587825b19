//! Calibration of the simulated detector (issue 16): precision and recall of the goal category
//! against the confidence threshold, overall and by distance band; false positives per frame
//! against the threshold; the frame-to-frame correlation of an instance's confidence; recall and
//! confidence against visible pixels and visible fraction; and the target from its best
//! viewpoint against farther views. `aprr calibrate-detector` prints these.
//!
//! Each sample is two frames of one episode's home: a view 0.5-4 m from a goal candidate facing
//! it within +-15 deg, and a view from a random navigable pose with a random heading (what
//! exploration sees). Around the first view two more look at the same candidate: one agent step
//! away (0.25 m forward or a 15 deg turn) and from the far side (90-180 deg around it). The
//! detector runs with threshold 0 and every threshold is applied afterwards: a detection passes
//! threshold t exactly when its confidence is at least t, and transient false positives at
//! threshold 0 thinned to t have their law at t, so one pass measures all thresholds.

use crate::pose_viewer::PoseViewer;
use crate::sim_detector::SimDetector;
use crate::sim_detector_config::SimDetectorConfig;
use aprr_perception::{Category, PerceptionError, PerceptionResult, Vocabulary};
use aprr_sim::{Episode, EpisodeGeometry, Home, HomeLibrary};
use aprr_types::{InstanceId, Pose2};
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Upper edges of the visible-pixel bins (pixels at 160x120); the last bin is open.
pub const PIXEL_BINS: [f32; 7] = [10.0, 20.0, 40.0, 80.0, 160.0, 320.0, f32::INFINITY];
/// Upper edges of the visible-fraction bins.
pub const FRACTION_BINS: [f32; 5] = [0.25, 0.5, 0.75, 0.95, 1.0001];
/// The thresholds of the sweep.
pub const THRESHOLDS: [f32; 9] = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9];
/// Upper edges of the distance bands (m); the last band is open.
pub const DISTANCE_BANDS: [f32; 4] = [1.0, 2.0, 3.0, f32::INFINITY];
/// Goal instances with fewer visible pixels (at 160x120) do not count as missed: a 3x3 blob is
/// below what any detector is asked to find.
pub const MIN_TARGET_PIXELS: f32 = 10.0;

/// One bin of a curve at the configured threshold.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Bin {
    /// Upper edge of the bin.
    pub upper: f32,
    /// Instances in the bin.
    pub count: u32,
    /// Fraction reported.
    pub recall: f32,
    /// Mean drawn confidence.
    pub mean_confidence: f32,
}

/// The goal category's figures at one threshold.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ThresholdRow {
    /// The threshold.
    pub threshold: f32,
    /// Share of goal-category detections that are an instance of the goal category.
    pub precision: f32,
    /// Share of visible goal instances (at least [`MIN_TARGET_PIXELS`]) detected as the goal.
    pub recall: f32,
    /// False positives of any category per frame (look-alikes, background spots, transient).
    pub false_positives_per_frame: f32,
    /// False goal detections per frame (what can lead an agent to a wrong stop).
    pub false_targets_per_frame: f32,
    /// False goal detections per frame from background spots (persistent).
    pub background_false_targets_per_frame: f32,
    /// False goal detections per frame from look-alike instances (persistent).
    pub look_alike_false_targets_per_frame: f32,
    /// Precision by distance band ([`DISTANCE_BANDS`]; NaN-free: 1 where nothing was detected).
    pub precision_by_distance: Vec<f32>,
    /// Recall by distance band.
    pub recall_by_distance: Vec<f32>,
}

/// Frame-to-frame correlation of one instance's confidence.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Correlation {
    /// Pairs seen from one agent step apart.
    pub nearby_pairs: u32,
    /// Correlation of the confidence one step apart.
    pub nearby_confidence: f32,
    /// Correlation of the confidence error (confidence minus the model quality) one step apart.
    pub nearby_error: f32,
    /// Pairs seen from 90-180 deg around the instance.
    pub far_pairs: u32,
    /// Correlation of the confidence from far-apart views.
    pub far_confidence: f32,
    /// Correlation of the confidence error from far-apart views.
    pub far_error: f32,
}

/// The calibration.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// Samples (each two frames, plus the correlation views).
    pub frames: u32,
    /// The configured threshold (the bins and viewpoint figures are at it).
    pub threshold: f32,
    /// Upper edges of the distance bands (m; the last is open).
    pub distance_bands: Vec<f32>,
    /// The sweep.
    pub thresholds: Vec<ThresholdRow>,
    /// Frame-to-frame correlation of the goal instance's confidence.
    pub correlation: Correlation,
    /// Goal objects by visible pixels.
    pub objects_by_pixels: Vec<Bin>,
    /// All vocabulary instances (objects and receptacles) by visible fraction.
    pub all_by_visible_fraction: Vec<Bin>,
    /// Mean confidence of the target seen from its best viewpoint (highest coverage).
    pub best_viewpoint_confidence: f32,
    /// Recall from the best viewpoint.
    pub best_viewpoint_recall: f32,
    /// Mean confidence of the target seen from 2.5-4 m (where visible).
    pub far_confidence: f32,
    /// Recall from 2.5-4 m.
    pub far_recall: f32,
}

fn bin_of(edges: &[f32], v: f32) -> usize {
    edges.iter().position(|&e| v < e).unwrap_or(edges.len() - 1)
}

struct Accum {
    edges: Vec<f32>,
    n: Vec<u32>,
    hit: Vec<u32>,
    conf: Vec<f64>,
}

impl Accum {
    fn new(edges: &[f32]) -> Self {
        Self {
            edges: edges.to_vec(),
            n: vec![0; edges.len()],
            hit: vec![0; edges.len()],
            conf: vec![0.0; edges.len()],
        }
    }
    fn add(&mut self, v: f32, reported: bool, confidence: f32) {
        let b = bin_of(&self.edges, v);
        self.n[b] += 1;
        self.hit[b] += u32::from(reported);
        self.conf[b] += confidence as f64;
    }
    fn bins(&self) -> Vec<Bin> {
        (0..self.edges.len())
            .map(|b| Bin {
                upper: self.edges[b],
                count: self.n[b],
                recall: self.hit[b] as f32 / self.n[b].max(1) as f32,
                mean_confidence: (self.conf[b] / self.n[b].max(1) as f64) as f32,
            })
            .collect()
    }
}

/// Counts per threshold and distance band.
#[derive(Default)]
struct Sweep {
    /// [threshold][band]: goal detections that are goal instances / all goal detections.
    true_detections: Vec<Vec<u32>>,
    goal_detections: Vec<Vec<u32>>,
    /// [threshold][band]: goal instances detected / visible goal instances (>= MIN_TARGET_PIXELS).
    found: Vec<Vec<u32>>,
    visible: Vec<u32>,
    /// [threshold]: false positives, false targets, background and look-alike false targets.
    fp: Vec<[u32; 4]>,
    frames: u32,
}

impl Sweep {
    fn new() -> Self {
        let (t, b) = (THRESHOLDS.len(), DISTANCE_BANDS.len());
        Self {
            true_detections: vec![vec![0; b]; t],
            goal_detections: vec![vec![0; b]; t],
            found: vec![vec![0; b]; t],
            visible: vec![0; b],
            fp: vec![[0; 4]; t],
            frames: 0,
        }
    }

    fn add_frame(&mut self, detector: &SimDetector, goal: Category, vocab: &Vocabulary) {
        self.frames += 1;
        for s in detector.sources() {
            let band = bin_of(&DISTANCE_BANDS, s.distance_m);
            let is_goal = s.category == goal;
            if is_goal && s.visible_pixels >= MIN_TARGET_PIXELS {
                self.visible[band] += 1;
            }
            for (ti, &t) in THRESHOLDS.iter().enumerate() {
                let passes = s.confidence >= t && vocab.contains(s.seen_as);
                if !passes {
                    continue;
                }
                if s.seen_as == goal {
                    self.goal_detections[ti][band] += 1;
                    if is_goal {
                        self.true_detections[ti][band] += 1;
                        if s.visible_pixels >= MIN_TARGET_PIXELS {
                            self.found[ti][band] += 1;
                        }
                    } else {
                        self.fp[ti][1] += 1;
                        self.fp[ti][3] += 1;
                    }
                }
                if s.seen_as != s.category {
                    self.fp[ti][0] += 1;
                }
            }
        }
        for f in detector.false_positives() {
            let band = bin_of(&DISTANCE_BANDS, f.distance_m);
            for (ti, &t) in THRESHOLDS.iter().enumerate() {
                if f.confidence < t {
                    continue;
                }
                self.fp[ti][0] += 1;
                if f.category == goal {
                    self.goal_detections[ti][band] += 1;
                    self.fp[ti][1] += 1;
                    self.fp[ti][2] += u32::from(f.spot.is_some());
                }
            }
        }
    }

    fn rows(&self) -> Vec<ThresholdRow> {
        let ratio = |a: u32, b: u32| if b == 0 { 1.0 } else { a as f32 / b as f32 };
        let per_frame = |n: u32| n as f32 / self.frames.max(1) as f32;
        THRESHOLDS
            .iter()
            .enumerate()
            .map(|(ti, &threshold)| {
                let sum = |v: &Vec<u32>| v.iter().sum::<u32>();
                let recall_by_distance = (0..DISTANCE_BANDS.len())
                    .map(|b| ratio(self.found[ti][b], self.visible[b]))
                    .collect();
                let precision_by_distance = (0..DISTANCE_BANDS.len())
                    .map(|b| ratio(self.true_detections[ti][b], self.goal_detections[ti][b]))
                    .collect();
                ThresholdRow {
                    threshold,
                    precision: ratio(
                        sum(&self.true_detections[ti]),
                        sum(&self.goal_detections[ti]),
                    ),
                    recall: ratio(sum(&self.found[ti]), sum(&self.visible)),
                    false_positives_per_frame: per_frame(self.fp[ti][0]),
                    false_targets_per_frame: per_frame(self.fp[ti][1]),
                    background_false_targets_per_frame: per_frame(self.fp[ti][2]),
                    look_alike_false_targets_per_frame: per_frame(self.fp[ti][3]),
                    precision_by_distance,
                    recall_by_distance,
                }
            })
            .collect()
    }
}

/// Pearson correlation of pairs (0 for fewer than 3).
fn pearson(pairs: &[(f32, f32)]) -> f32 {
    if pairs.len() < 3 {
        return 0.0;
    }
    let n = pairs.len() as f64;
    let (ma, mb) = pairs.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + p.0 as f64 / n, b + p.1 as f64 / n)
    });
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for &(a, b) in pairs {
        let (da, db) = (a as f64 - ma, b as f64 - mb);
        sab += da * db;
        saa += da * da;
        sbb += db * db;
    }
    if saa == 0.0 || sbb == 0.0 {
        0.0
    } else {
        (sab / (saa * sbb).sqrt()) as f32
    }
}

/// A viewer and the detector it runs.
struct Viewer {
    view: PoseViewer,
    detector: SimDetector,
}

impl Viewer {
    /// Renders `pose` and runs the detector (its records then describe this frame).
    fn look(
        &mut self,
        home: &Home,
        camera_config: &aprr_sim::CameraConfig,
        pose: Pose2,
        vocab: &Vocabulary,
    ) -> PerceptionResult<()> {
        self.view
            .look(home, camera_config, pose, &mut self.detector, vocab)
            .map(|_| ())
    }

    /// The record of `id` in the last frame: (confidence, error, taken for what it is).
    fn seen(&self, id: InstanceId) -> Option<(f32, f32, bool)> {
        self.detector
            .sources()
            .iter()
            .find(|s| s.instance == id)
            .map(|s| (s.confidence, s.error, s.seen_as == s.category))
    }
}

/// A navigable pose `r` m from `target` at azimuth `a` (rad), facing it within `jitter` rad.
fn facing(home: &Home, target: Vec2, r: f32, a: f32, jitter: f32) -> Option<Pose2> {
    let p = target + Vec2::from_angle(a) * r;
    let yaw = (target - p).to_angle() + jitter;
    home.nav
        .is_navigable(p)
        .then_some(Pose2::new(p.x, p.y, yaw))
}

/// One agent step from `pose`: 0.25 m forward (when navigable) or a 15 deg turn.
fn one_step(home: &Home, pose: Pose2, rng: &mut ChaCha8Rng) -> Pose2 {
    let turn = 15f32.to_radians();
    match rng.random_range(0..3) {
        0 => {
            let p = Vec2::new(pose.x, pose.y) + Vec2::from_angle(pose.yaw) * 0.25;
            if home.nav.is_navigable(p) {
                return Pose2::new(p.x, p.y, pose.yaw);
            }
            Pose2::new(pose.x, pose.y, pose.yaw + turn)
        }
        1 => Pose2::new(pose.x, pose.y, pose.yaw + turn),
        _ => Pose2::new(pose.x, pose.y, pose.yaw - turn),
    }
}

/// Confidence and error pairs of one instance seen from two views.
#[derive(Default)]
struct Pairs {
    confidence: Vec<(f32, f32)>,
    error: Vec<(f32, f32)>,
}

impl Pairs {
    /// Adds the pair when the instance was seen, and taken for what it is, in both views.
    fn add(&mut self, a: Option<(f32, f32, bool)>, b: Option<(f32, f32, bool)>) {
        if let (Some((c0, e0, true)), Some((c1, e1, true))) = (a, b) {
            self.confidence.push((c0, c1));
            self.error.push((e0, e1));
        }
    }
}

/// Views and counters of a calibration run.
struct Run {
    viewer: Viewer,
    rng: ChaCha8Rng,
    sweep: Sweep,
    by_pixels: Accum,
    by_fraction: Accum,
    best: (u32, u32, f64),
    far: (u32, u32, f64),
    nearby: Pairs,
    far_apart: Pairs,
    threshold: f32,
}

impl Run {
    /// Records the curves at the configured threshold for the last frame.
    fn add_curves(&mut self, goal: Category) {
        let t = self.threshold;
        for s in self.viewer.detector.sources() {
            let reported = s.confidence >= t && s.seen_as == s.category;
            if s.category == goal {
                self.by_pixels.add(s.visible_pixels, reported, s.confidence);
            }
            self.by_fraction
                .add(s.visible_fraction, reported, s.confidence);
        }
    }

    fn sample(&mut self, library: &HomeLibrary, e: &Episode) -> PerceptionResult<()> {
        let home = library
            .get(e.split, e.home.0)
            .map_err(|err| PerceptionError::Config {
                field: "episode".into(),
                message: err.to_string(),
            })?;
        let geometry = EpisodeGeometry::new(&home, &e.goal);
        if geometry.candidates.is_empty() {
            return Ok(());
        }
        let object = geometry.candidates[self.rng.random_range(0..geometry.candidates.len())];
        let (target, target_id) = (
            home.objects[object].center.truncate(),
            home.objects[object].id,
        );
        let vocab = Vocabulary::for_goal(e.goal);
        let goal = vocab.categories[0];
        let camera = library.config().camera.clone();
        let rng = &mut self.rng;
        let view = (0..50).find_map(|_| {
            let (r, a) = (
                rng.random_range(0.5..4.0f32),
                rng.random_range(0.0..std::f32::consts::TAU),
            );
            let jitter = rng.random_range(-15.0f32..15.0).to_radians();
            facing(&home, target, r, a, jitter).map(|p| (p, r, a))
        });
        // The view around the target, its neighbour one step away and its far side.
        if let Some((pose, r, a)) = view {
            self.viewer.look(&home, &camera, pose, &vocab)?;
            self.sweep.add_frame(&self.viewer.detector, goal, &vocab);
            self.add_curves(goal);
            let first = self.viewer.seen(target_id);
            if let (Some((c, _, ok)), true) = (first, r >= 2.5) {
                let hit = u32::from(ok && c >= self.threshold);
                self.far = (self.far.0 + 1, self.far.1 + hit, self.far.2 + c as f64);
            }
            let next = one_step(&home, pose, &mut self.rng);
            self.viewer.look(&home, &camera, next, &vocab)?;
            self.nearby.add(first, self.viewer.seen(target_id));
            let around = a + self.rng.random_range(90.0f32..270.0).to_radians();
            if let Some(p) = facing(&home, target, r, around, 0.0) {
                self.viewer.look(&home, &camera, p, &vocab)?;
                self.far_apart.add(first, self.viewer.seen(target_id));
            }
        }
        // A frame from anywhere (what exploration sees).
        let g = &home.nav.geometry;
        let cell = (0..200)
            .map(|_| self.rng.random_range(0..g.len()))
            .find(|&i| home.nav.component[i] == home.main_component);
        if let Some(i) = cell {
            let p = g.center(i / g.cols, i % g.cols);
            let yaw = self.rng.random_range(0.0..std::f32::consts::TAU);
            self.viewer
                .look(&home, &camera, Pose2::new(p.x, p.y, yaw), &vocab)?;
            self.sweep.add_frame(&self.viewer.detector, goal, &vocab);
            self.add_curves(goal);
        }
        // The target from its best viewpoint.
        let vps = &home.viewpoints[object];
        if let Some(v) = vps.iter().max_by(|a, b| a.coverage.total_cmp(&b.coverage)) {
            let pose = Pose2::new(v.position.x, v.position.y, v.yaw);
            self.viewer.look(&home, &camera, pose, &vocab)?;
            if let Some((c, _, ok)) = self.viewer.seen(target_id) {
                let hit = u32::from(ok && c >= self.threshold);
                self.best = (self.best.0 + 1, self.best.1 + hit, self.best.2 + c as f64);
            }
        }
        Ok(())
    }
}

/// Samples `frames` views of `episodes`' homes with `config` and returns the calibration.
pub fn calibrate(
    library: &HomeLibrary,
    episodes: &[Episode],
    config: &SimDetectorConfig,
    frames: u32,
    seed: u64,
) -> PerceptionResult<Calibration> {
    let mut all_thresholds = config.clone();
    all_thresholds.threshold = 0.0;
    let mut run = Run {
        viewer: Viewer {
            view: PoseViewer::new(),
            detector: SimDetector::new(all_thresholds, seed)?,
        },
        rng: ChaCha8Rng::seed_from_u64(seed),
        sweep: Sweep::new(),
        by_pixels: Accum::new(&PIXEL_BINS),
        by_fraction: Accum::new(&FRACTION_BINS),
        best: (0, 0, 0.0),
        far: (0, 0, 0.0),
        nearby: Pairs::default(),
        far_apart: Pairs::default(),
        threshold: config.threshold,
    };
    for k in 0..frames as usize {
        if !episodes.is_empty() {
            run.sample(library, &episodes[k % episodes.len()])?;
        }
    }
    let mean = |(n, _, c): (u32, u32, f64)| (c / n.max(1) as f64) as f32;
    let recall = |(n, h, _): (u32, u32, f64)| h as f32 / n.max(1) as f32;
    Ok(Calibration {
        frames,
        threshold: config.threshold,
        distance_bands: DISTANCE_BANDS.to_vec(),
        thresholds: run.sweep.rows(),
        correlation: Correlation {
            nearby_pairs: run.nearby.confidence.len() as u32,
            nearby_confidence: pearson(&run.nearby.confidence),
            nearby_error: pearson(&run.nearby.error),
            far_pairs: run.far_apart.confidence.len() as u32,
            far_confidence: pearson(&run.far_apart.confidence),
            far_error: pearson(&run.far_apart.error),
        },
        objects_by_pixels: run.by_pixels.bins(),
        all_by_visible_fraction: run.by_fraction.bins(),
        best_viewpoint_confidence: mean(run.best),
        best_viewpoint_recall: recall(run.best),
        far_confidence: mean(run.far),
        far_recall: recall(run.far),
    })
}

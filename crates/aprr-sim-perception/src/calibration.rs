//! Calibration of the simulated detector: recall and mean confidence against visible pixels and
//! visible fraction, false positives per frame, and confidence at a target's best viewpoint
//! against farther views. `aprr calibrate-detector` prints these curves.
//!
//! Frames are sampled around the targets of val episodes: for each sample, a navigable point
//! 0.5-4 m from one candidate, facing it within +-15 deg, with the episode's goal vocabulary.

use crate::sim_detector::SimDetector;
use crate::sim_detector_config::SimDetectorConfig;
use crate::sim_perception::{SimFrame, SimPerception};
use aprr_perception::{Category, Detections, PerceptionResult, Vocabulary};
use aprr_sim::{Camera, Episode, EpisodeGeometry, Frame, GroundTruth, Home, HomeLibrary, Renderer};
use aprr_types::Pose2;
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Upper edges of the visible-pixel bins (pixels at 160x120); the last bin is open.
pub const PIXEL_BINS: [f32; 7] = [10.0, 20.0, 40.0, 80.0, 160.0, 320.0, f32::INFINITY];
/// Upper edges of the visible-fraction bins.
pub const FRACTION_BINS: [f32; 5] = [0.25, 0.5, 0.75, 0.95, 1.0001];

/// One bin of a curve.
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

/// The calibration curves.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Calibration {
    /// Frames sampled.
    pub frames: u32,
    /// Target objects by visible pixels.
    pub objects_by_pixels: Vec<Bin>,
    /// All vocabulary instances (objects and receptacles) by visible fraction.
    pub all_by_visible_fraction: Vec<Bin>,
    /// Mean false positives per frame.
    pub false_positives_per_frame: f32,
    /// Mean confidence of the target seen from its best viewpoint (highest coverage), and recall.
    pub best_viewpoint_confidence: f32,
    /// Recall from the best viewpoint.
    pub best_viewpoint_recall: f32,
    /// Mean confidence of the target seen from 2.5-4 m (where visible), and recall.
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

/// A renderer and detector pair that looks at the home from arbitrary poses.
struct Viewer {
    renderer: Renderer,
    frame: Frame,
    detector: SimDetector,
    out: Detections,
}

impl Viewer {
    /// Renders `pose` and runs the detector; returns the target's (reported, confidence) if seen.
    fn look(
        &mut self,
        home: &Home,
        camera_config: &aprr_sim::CameraConfig,
        pose: Pose2,
        vocab: &Vocabulary,
        target: aprr_types::InstanceId,
    ) -> PerceptionResult<Option<(bool, f32)>> {
        let camera = Camera::from_agent(camera_config, pose);
        self.renderer.render(&home.scene, &camera, &mut self.frame);
        let truth = GroundTruth {
            instances: &self.frame.instances,
            scene: &home.scene,
            candidates: &[],
            camera,
        };
        let frame = SimFrame {
            rgb: &self.frame.rgb,
            depth: &self.frame.depth,
            truth,
        };
        self.detector.detect(&frame, vocab, &mut self.out)?;
        Ok(self
            .detector
            .sources()
            .iter()
            .find(|s| s.instance == target)
            .map(|s| (s.reported, s.confidence)))
    }
}

/// Samples `frames` views around val targets with `config` and returns the curves.
pub fn calibrate(
    library: &HomeLibrary,
    episodes: &[Episode],
    config: &SimDetectorConfig,
    frames: u32,
    seed: u64,
) -> PerceptionResult<Calibration> {
    let camera_config = library.config().camera.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut viewer = Viewer {
        renderer: Renderer::new(),
        frame: Frame::default(),
        detector: SimDetector::new(config.clone(), seed)?,
        out: Detections::default(),
    };
    let (mut by_pixels, mut by_fraction) = (Accum::new(&PIXEL_BINS), Accum::new(&FRACTION_BINS));
    let (mut fps, mut best, mut far) = (0u64, (0u32, 0u32, 0.0f64), (0u32, 0u32, 0.0f64));
    for k in 0..frames {
        let e = &episodes[k as usize % episodes.len()];
        let home = library.get(e.split, e.home.0).map_err(|err| {
            aprr_perception::PerceptionError::Config {
                field: "episode".into(),
                message: err.to_string(),
            }
        })?;
        let geometry = EpisodeGeometry::new(&home, &e.goal);
        let Some(&object) = geometry.candidates.first() else {
            continue;
        };
        let target = home.objects[object].center.truncate();
        let target_id = home.objects[object].id;
        let vocab = Vocabulary::for_goal(e.goal);
        // A random view 0.5-4 m away, facing the target within +-15 deg.
        let pose = (0..50).find_map(|_| {
            let (r, a) = (
                rng.random_range(0.5..4.0f32),
                rng.random_range(0.0..std::f32::consts::TAU),
            );
            let p = target + Vec2::from_angle(a) * r;
            let yaw = (target - p).to_angle() + rng.random_range(-15.0f32..15.0).to_radians();
            home.nav
                .is_navigable(p)
                .then_some((Pose2::new(p.x, p.y, yaw), r))
        });
        let Some((pose, r)) = pose else { continue };
        let seen = viewer.look(&home, &camera_config, pose, &vocab, target_id)?;
        fps += viewer.detector.false_positives() as u64;
        for s in viewer.detector.sources() {
            if matches!(s.category, Category::Object(_)) {
                by_pixels.add(s.visible_pixels, s.reported, s.confidence);
            }
            by_fraction.add(s.visible_fraction, s.reported, s.confidence);
        }
        if let (Some((rep, conf)), true) = (seen, r >= 2.5) {
            far = (far.0 + 1, far.1 + u32::from(rep), far.2 + conf as f64);
        }
        // The same target from its best viewpoint.
        let vps = &home.viewpoints[object];
        if let Some(v) = vps.iter().max_by(|a, b| a.coverage.total_cmp(&b.coverage)) {
            let pose = Pose2::new(v.position.x, v.position.y, v.yaw);
            if let Some((rep, conf)) =
                viewer.look(&home, &camera_config, pose, &vocab, target_id)?
            {
                best = (best.0 + 1, best.1 + u32::from(rep), best.2 + conf as f64);
            }
        }
    }
    let mean = |(n, _, c): (u32, u32, f64)| (c / n.max(1) as f64) as f32;
    let recall = |(n, h, _): (u32, u32, f64)| h as f32 / n.max(1) as f32;
    Ok(Calibration {
        frames,
        objects_by_pixels: by_pixels.bins(),
        all_by_visible_fraction: by_fraction.bins(),
        // Each sample looks twice (random view and best viewpoint); false positives are counted
        // on the random views only.
        false_positives_per_frame: fps as f32 / frames.max(1) as f32,
        best_viewpoint_confidence: mean(best),
        best_viewpoint_recall: recall(best),
        far_confidence: mean(far),
        far_recall: recall(far),
    })
}

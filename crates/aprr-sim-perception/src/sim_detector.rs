//! The simulated detector (`sim-detector`), the stand-in for fine-tuned YOLO-World + SAM2 (TASK.md
//! section 4; the paper's YW*+S2 rows).
//!
//! Model (TASK.md section 4; issue 16), per instance visible in the frame whose category, or
//! whose look-alike's, is in the vocabulary:
//!
//! ```text
//! n   = visible pixels, rescaled to a 160x120 frame
//! v   = visible fraction = n / silhouette pixels (1 unoccluded, lower when occluded)
//! d   = mean depth of the visible pixels (m);  a = angle of the mask centroid off the optical axis
//! q   = (1 - exp(-n / pixel_scale)) * v^visible_exponent * exp(-d / distance_scale_m)
//!       * (1 - angle_falloff * (a / corner angle)^2)
//! e   = view_noise * F_i(view) + frame_noise * N(0, 1)        (F_i: the instance's view field)
//! confused  = U_i(view) < c_i      (U_i = Phi(G_i(view)), c_i ~ Beta(1, (1 - r) / r), mean r = confusion_rate)
//! category  = the look-alike if confused, else the true one
//! confidence = clamp((look_alike_confidence if confused else 1) * q + e, 0, 1)
//! reported when the category is in the vocabulary and confidence >= threshold
//! ```
//!
//! `view` is the azimuth of the camera around the instance and its distance: `F_i` and `G_i` are
//! smooth seeded fields over it (`view_field.rs`), so an error repeats from nearby views and a
//! look-alike that fools the detector once fools it again from a similar view; `c_i` belongs to
//! the instance (most look-alikes rarely confuse, a few often). False positives:
//!
//! * transient: Poisson(`false_positives_per_frame * exp((0.5 - t) / s)`) blobs at random pixels
//!   per frame (t the threshold, s `false_positive_confidence_scale`), confidence `t + Exp(s)`:
//!   the confidence of all false positives is exponential with scale s, so every 0.1 off the
//!   threshold multiplies them by `exp(0.1 / s)`;
//! * background spots: Poisson(`background_spots_per_receptacle`) fixed points per receptacle
//!   surface with a persistent confidence `Exp(s)`, plus the view error: a spot that passes the
//!   threshold is reported as the goal object, a small blob on the receptacle, each time it is
//!   seen from such a view.
//!
//! Each mask boundary pixel flips with probability `mask_boundary_flip`. Per-frame draws come
//! from one ChaCha8 stream, restarted by `reset(seed)`, in a fixed order; persistent errors are
//! hashes of (config seed, scene seed, instance): the same seed and frames give the same
//! detections.

use crate::gt_detector::instance_masks;
use crate::look_alikes::look_alike;
use crate::scene_errors::{BackgroundSpot, ErrorSeeds, SceneErrors, instance_key};
use crate::sim_detector_config::SimDetectorConfig;
use crate::sim_perception::{SimFrame, SimPerception};
use crate::view_field::{Lattice, View, field, hashed_uniform, normal_cdf};
use aprr_perception::{Category, Detection, Detections, PerceptionResult, Vocabulary, mask_bbox};
use aprr_sim::{GroundTruth, Renderer};
use aprr_types::InstanceId;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Version of the simulated detector's model: 1 per-frame noise and look-alikes that only
/// dropped targets; 2 errors tied to instances and views, look-alikes reported as targets,
/// threshold-dependent and persistent false positives (issue 16).
pub const SIM_DETECTOR_VERSION: u32 = 2;

/// Streams of an instance's persistent errors.
const STREAM_VIEW_ERROR: u64 = 1;
const STREAM_CONFUSION_FIELD: u64 = 2;
const STREAM_CONFUSABILITY: u64 = 3;

/// What the detector made of one visible instance in the last frame (for calibration and tests;
/// it names ground-truth instances, so agents never see it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    /// The instance.
    pub instance: InstanceId,
    /// Its true category.
    pub category: Category,
    /// The category it was taken for (its look-alike when confused).
    pub seen_as: Category,
    /// Visible pixels rescaled to a 160x120 frame.
    pub visible_pixels: f32,
    /// Visible fraction of its silhouette.
    pub visible_fraction: f32,
    /// Mean depth of its visible pixels (m).
    pub distance_m: f32,
    /// Model quality q in [0, 1].
    pub quality: f32,
    /// The confidence error drawn (view and frame parts together).
    pub error: f32,
    /// Drawn confidence.
    pub confidence: f32,
    /// Whether it was reported (confidence above the threshold and `seen_as` in the vocabulary).
    pub reported: bool,
}

/// A false positive of the last frame that was reported (for calibration and tests).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FalsePositive {
    /// Reported category.
    pub category: Category,
    /// Its confidence.
    pub confidence: f32,
    /// Mean depth of its mask (m).
    pub distance_m: f32,
    /// The background spot it came from (`None`: transient).
    pub spot: Option<usize>,
}

/// The simulated detector.
#[derive(Clone, Debug)]
pub struct SimDetector {
    config: SimDetectorConfig,
    rng: ChaCha8Rng,
    renderer: Renderer,
    slots: Vec<u32>,
    truth: Detections,
    errors: SceneErrors,
    sources: Vec<Source>,
    false_positives: Vec<FalsePositive>,
    scratch: Vec<u8>,
}

impl SimDetector {
    /// A detector with `config` (validated), seeded with `seed`.
    pub fn new(config: SimDetectorConfig, seed: u64) -> PerceptionResult<Self> {
        config.validate()?;
        Ok(Self {
            config,
            rng: ChaCha8Rng::seed_from_u64(seed),
            renderer: Renderer::new(),
            slots: Vec::new(),
            truth: Detections::default(),
            errors: SceneErrors::default(),
            sources: Vec::new(),
            false_positives: Vec::new(),
            scratch: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SimDetectorConfig {
        &self.config
    }

    /// Per-instance record of the last frame.
    pub fn sources(&self) -> &[Source] {
        &self.sources
    }

    /// False positives reported in the last frame.
    pub fn false_positives(&self) -> &[FalsePositive] {
        &self.false_positives
    }

    /// The background spots of the last frame's scene.
    pub fn background_spots(&self) -> &[BackgroundSpot] {
        &self.errors.spots
    }

    fn normal(&mut self) -> f32 {
        let u1: f32 = self.rng.random_range(f32::EPSILON..1.0);
        let u2: f32 = self.rng.random();
        (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
    }

    fn poisson(&mut self, mean: f32) -> u32 {
        let (limit, mut k, mut p) = ((-mean).exp(), 0, 1.0f32);
        loop {
            p *= self.rng.random::<f32>();
            if p <= limit || k > 1000 {
                return k;
            }
            k += 1;
        }
    }

    fn lattice(&self) -> Lattice {
        Lattice {
            azimuth_bins: self.config.view_azimuth_bins,
            distance_m: self.config.view_distance_m,
        }
    }

    /// The confidence error of a thing with error key `key` seen from `view`.
    fn error(&mut self, key: u64, view: View) -> f32 {
        self.config.view_noise * field(key, self.lattice(), view)
            + self.config.frame_noise * self.normal()
    }

    /// Whether instance `id` is taken for its look-alike from `view`.
    fn confused(&self, truth: &GroundTruth<'_>, id: InstanceId, view: View) -> bool {
        let r = self.config.confusion_rate;
        let key = |stream| instance_key(self.config.seed, truth.scene, id, stream);
        // Beta(1, b) with mean r: c = 1 - (1 - w)^(1 / b), b = (1 - r) / r.
        let c = if r >= 1.0 {
            1.0
        } else if r <= 0.0 {
            return false;
        } else {
            1.0 - (1.0 - hashed_uniform(key(STREAM_CONFUSABILITY))).powf(r / (1.0 - r))
        };
        normal_cdf(field(key(STREAM_CONFUSION_FIELD), self.lattice(), view)) < c
    }

    /// Model quality of a visible instance (see the module docs).
    fn quality(
        &self,
        truth: &GroundTruth<'_>,
        depth: &[f32],
        mask: &[u32],
        silhouette: u32,
    ) -> (f32, f32, f32, f32) {
        let (h, w) = (truth.instances.height, truth.instances.width);
        let n = mask.len() as f32 * (160.0 * 120.0) / (h * w) as f32;
        let v = (mask.len() as f32 / silhouette.max(1) as f32).min(1.0);
        let d = mean_depth(depth, mask);
        let (sx, sy) = mask.iter().fold((0.0, 0.0), |(x, y), &p| {
            (x + (p as usize % w) as f32, y + (p as usize / w) as f32)
        });
        let (cx, cy) = (
            sx / mask.len() as f32 + 0.5 - w as f32 / 2.0,
            sy / mask.len() as f32 + 0.5 - h as f32 / 2.0,
        );
        let f = truth.camera.focal;
        let angle = ((cx * cx + cy * cy).sqrt() / f).atan();
        let corner = (((w * w + h * h) as f32).sqrt() / 2.0 / f).atan();
        let c = &self.config;
        let q = (1.0 - (-n / c.pixel_scale).exp())
            * v.powf(c.visible_exponent)
            * (-d / c.distance_scale_m).exp()
            * (1.0 - c.angle_falloff * (angle / corner).powi(2));
        (q.clamp(0.0, 1.0), n, v, d)
    }
    /// Flips boundary pixels of a mask in and out with probability `mask_boundary_flip / 2` each.
    fn perturb_mask(&mut self, mask: &mut Vec<u32>, width: usize, height: usize) {
        let Some([x0, y0, x1, y1]) = mask_bbox(mask, width) else {
            return;
        };
        let (x0, y0) = (x0.saturating_sub(1) as usize, y0.saturating_sub(1) as usize);
        let (x1, y1) = (
            (x1 as usize + 1).min(width - 1),
            (y1 as usize + 1).min(height - 1),
        );
        let (bw, bh) = (x1 - x0 + 1, y1 - y0 + 1);
        let mut grid = std::mem::take(&mut self.scratch);
        grid.clear();
        grid.resize(bw * bh, 0);
        for &p in mask.iter() {
            grid[(p as usize / width - y0) * bw + (p as usize % width - x0)] = 1;
        }
        let p_flip = self.config.mask_boundary_flip / 2.0;
        mask.clear();
        for y in 0..bh {
            for x in 0..bw {
                let inside = grid[y * bw + x] == 1;
                let differs = [(0, -1), (0, 1), (-1, 0), (1, 0)].iter().any(|&(dx, dy)| {
                    let (nx, ny) = (x as i64 + dx, y as i64 + dy);
                    let n = if nx < 0 || ny < 0 || nx >= bw as i64 || ny >= bh as i64 {
                        0
                    } else {
                        grid[ny as usize * bw + nx as usize]
                    };
                    (n == 1) != inside
                });
                let flip = differs && self.rng.random::<f32>() < p_flip;
                if inside != flip {
                    mask.push(((y + y0) * width + x + x0) as u32);
                }
            }
        }
        self.scratch = grid;
    }

    /// Transient false positives: Poisson blobs at random pixels, confidence `t + Exp(s)`.
    fn add_transient(&mut self, vocabulary: &Vocabulary, depth: &[f32], out: &mut Detections) {
        let (h, w) = (out.height, out.width);
        let (t, s) = (
            self.config.threshold,
            self.config.false_positive_confidence_scale,
        );
        let mean = (self.config.false_positives_per_frame * ((0.5 - t) / s).exp()).min(100.0);
        for _ in 0..self.poisson(mean) {
            let category = if self.rng.random_bool(0.5) {
                vocabulary.categories[0]
            } else {
                vocabulary.categories[self.rng.random_range(0..vocabulary.categories.len())]
            };
            let center = (self.rng.random_range(0..w), self.rng.random_range(0..h));
            let r = (self.rng.random_range(2.0..6.0f32) * h as f32 / 160.0).max(1.0);
            let mask = disc(center, r, w, h, |_| true);
            let u: f32 = self.rng.random();
            let confidence = (t - s * (1.0 - u).ln()).min(1.0);
            self.push_false_positive(category, confidence, depth, mask, None, out);
        }
    }

    /// Background spots in view: each fires as the goal object when its confidence passes.
    fn add_spots(
        &mut self,
        truth: &GroundTruth<'_>,
        vocabulary: &Vocabulary,
        depth: &[f32],
        out: &mut Detections,
    ) {
        let (w, h) = (truth.instances.width, truth.instances.height);
        let cam = &truth.camera;
        for k in 0..self.errors.spots.len() {
            let spot = self.errors.spots[k];
            let q = cam.to_camera(spot.point);
            if q.z < 0.1 {
                continue;
            }
            let (c, r) = cam.project_camera(q);
            if c < 0.0 || r < 0.0 || c >= w as f32 || r >= h as f32 {
                continue;
            }
            let p = r as usize * w + c as usize;
            let on_surface = truth.instances.data[p] == spot.receptacle
                && (depth[p] - q.z).abs() < 0.05 + 0.02 * q.z;
            if !on_surface {
                continue;
            }
            let view = View::of(spot.point.truncate(), cam.origin.truncate());
            let confidence = (spot.peak + self.error(spot.key, view)).clamp(0.0, 1.0);
            if confidence < self.config.threshold {
                continue;
            }
            let radius = (0.05 * cam.focal / q.z).max(1.0);
            let ids = &truth.instances.data;
            let mask = disc((c as usize, r as usize), radius, w, h, |p| {
                ids[p] == spot.receptacle
            });
            if mask.len() >= 2 {
                let goal = vocabulary.categories[0];
                self.push_false_positive(goal, confidence, depth, mask, Some(k), out);
            }
        }
    }

    fn push_false_positive(
        &mut self,
        category: Category,
        confidence: f32,
        depth: &[f32],
        mask: Vec<u32>,
        spot: Option<usize>,
        out: &mut Detections,
    ) {
        let Some(bbox) = mask_bbox(&mask, out.width) else {
            return;
        };
        self.false_positives.push(FalsePositive {
            category,
            confidence,
            distance_m: mean_depth(depth, &mask),
            spot,
        });
        out.items.push(Detection {
            category,
            confidence,
            bbox,
            mask,
        });
    }

    /// What the detector makes of one visible instance.
    fn judge(
        &mut self,
        frame: &SimFrame<'_>,
        id: InstanceId,
        category: Category,
        mask: &[u32],
    ) -> Source {
        let truth = &frame.truth;
        let silhouette = self.renderer.silhouette(truth.scene, &truth.camera, id);
        let (quality, n, v, d) = self.quality(truth, &frame.depth.data, mask, silhouette);
        let center = self
            .errors
            .centers
            .get(id.0 as usize)
            .copied()
            .unwrap_or_default();
        let view = View::of(center, truth.camera.origin.truncate());
        let key = instance_key(self.config.seed, truth.scene, id, STREAM_VIEW_ERROR);
        let error = self.error(key, view);
        let (seen_as, scale) = match look_alike(category) {
            Some(other) if self.confused(truth, id, view) => {
                (other, self.config.look_alike_confidence)
            }
            _ => (category, 1.0),
        };
        let confidence = (scale * quality + error).clamp(0.0, 1.0);
        Source {
            instance: id,
            category,
            seen_as,
            visible_pixels: n,
            visible_fraction: v,
            distance_m: d,
            quality,
            error,
            confidence,
            reported: false,
        }
    }
}

/// Mean depth of a mask's pixels (m).
fn mean_depth(depth: &[f32], mask: &[u32]) -> f32 {
    mask.iter().map(|&p| depth[p as usize]).sum::<f32>() / mask.len().max(1) as f32
}

/// The pixels within `r` of `center` that `keep` accepts.
fn disc(
    center: (usize, usize),
    r: f32,
    w: usize,
    h: usize,
    keep: impl Fn(usize) -> bool,
) -> Vec<u32> {
    let (cx, cy, ri) = (center.0 as i64, center.1 as i64, r as i64);
    let mut mask = Vec::new();
    for y in (cy - ri).max(0)..=(cy + ri).min(h as i64 - 1) {
        for x in (cx - ri).max(0)..=(cx + ri).min(w as i64 - 1) {
            let p = y as usize * w + x as usize;
            if ((x - cx).pow(2) + (y - cy).pow(2)) as f32 <= r * r && keep(p) {
                mask.push(p as u32);
            }
        }
    }
    mask
}

impl SimPerception for SimDetector {
    fn detect(
        &mut self,
        frame: &SimFrame<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()> {
        let truth = &frame.truth;
        self.errors.update(
            truth.scene,
            &ErrorSeeds {
                seed: self.config.seed,
                spots_per_receptacle: self.config.background_spots_per_receptacle,
                confidence_scale: self.config.false_positive_confidence_scale,
            },
        );
        let mut seen = std::mem::take(&mut self.truth);
        let wanted = |c: Category| {
            vocabulary.contains(c) || look_alike(c).is_some_and(|l| vocabulary.contains(l))
        };
        let ids = instance_masks(truth, &wanted, &mut self.slots, &mut seen);
        out.reset(seen.height, seen.width);
        self.sources.clear();
        self.false_positives.clear();
        for (id, det) in ids.iter().zip(seen.items.iter_mut()) {
            let mut source = self.judge(frame, *id, det.category, &det.mask);
            source.reported =
                source.confidence >= self.config.threshold && vocabulary.contains(source.seen_as);
            self.sources.push(source);
            if source.reported {
                let mut mask = std::mem::take(&mut det.mask);
                self.perturb_mask(&mut mask, seen.width, seen.height);
                if let Some(bbox) = mask_bbox(&mask, seen.width) {
                    out.items.push(Detection {
                        category: source.seen_as,
                        confidence: source.confidence,
                        bbox,
                        mask,
                    });
                }
            }
        }
        self.truth = seen;
        self.add_spots(truth, vocabulary, &frame.depth.data, out);
        self.add_transient(vocabulary, &frame.depth.data, out);
        Ok(())
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn fork(&self) -> Option<Box<dyn SimPerception>> {
        Some(Box::new(self.clone()))
    }

    fn reads_rgb(&self) -> bool {
        false
    }
}

//! The simulated detector (`sim-detector`), the stand-in for fine-tuned YOLO-World + SAM2 (TASK.md
//! section 4; the paper's YW*+S2 rows).
//!
//! Model, per instance of the vocabulary visible in the frame (from the ground-truth masks):
//!
//! ```text
//! n   = visible pixels, rescaled to a 160x120 frame
//! v   = visible fraction = n / silhouette pixels (1 unoccluded, lower when occluded)
//! d   = mean depth of the visible pixels (m);  a = angle of the mask centroid off the optical axis
//! q   = (1 - exp(-n / pixel_scale)) * v^visible_exponent * exp(-d / distance_scale_m)
//!       * (1 - angle_falloff * (a / corner angle)^2)
//! confidence = clamp(q + N(0, confidence_noise), 0, 1); reported when >= threshold
//! ```
//!
//! With probability `confusion_rate` an instance with a look-alike category is reported as the
//! look-alike; `false_positives_per_frame` (Poisson) blobs of random vocabulary categories
//! appear; each mask boundary pixel flips with probability `mask_boundary_flip`. All draws come
//! from one ChaCha8 stream, restarted by `reset(seed)`, in a fixed order: the same seed and frames
//! give the same detections.

use crate::gt_detector::instance_masks;
use crate::look_alikes::look_alike;
use crate::sim_detector_config::SimDetectorConfig;
use crate::sim_perception::{SimFrame, SimPerception};
use aprr_perception::{Category, Detection, Detections, PerceptionResult, Vocabulary, mask_bbox};
use aprr_sim::{GroundTruth, Renderer};
use aprr_types::InstanceId;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What the detector made of one visible instance in the last frame (for calibration and tests;
/// it names ground-truth instances, so agents never see it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Source {
    /// The instance.
    pub instance: InstanceId,
    /// Its true category.
    pub category: Category,
    /// Visible pixels rescaled to a 160x120 frame.
    pub visible_pixels: f32,
    /// Visible fraction of its silhouette.
    pub visible_fraction: f32,
    /// Mean depth of its visible pixels (m).
    pub distance_m: f32,
    /// Model quality q in [0, 1].
    pub quality: f32,
    /// Drawn confidence.
    pub confidence: f32,
    /// Whether it was reported (confidence above the threshold and category in the vocabulary).
    pub reported: bool,
}

/// The simulated detector.
#[derive(Debug)]
pub struct SimDetector {
    config: SimDetectorConfig,
    rng: ChaCha8Rng,
    renderer: Renderer,
    slots: Vec<u32>,
    truth: Detections,
    sources: Vec<Source>,
    false_positives: u32,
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
            sources: Vec::new(),
            false_positives: 0,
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
    pub fn false_positives(&self) -> u32 {
        self.false_positives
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
        let d = mask.iter().map(|&p| depth[p as usize]).sum::<f32>() / mask.len().max(1) as f32;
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

    fn add_false_positives(&mut self, vocabulary: &Vocabulary, out: &mut Detections) {
        let (h, w) = (out.height, out.width);
        let k = self.poisson(self.config.false_positives_per_frame);
        self.false_positives = k;
        for _ in 0..k {
            let category = if self.rng.random_bool(0.5) {
                vocabulary.categories[0]
            } else {
                vocabulary.categories[self.rng.random_range(0..vocabulary.categories.len())]
            };
            let (cx, cy) = (
                self.rng.random_range(0..w) as i64,
                self.rng.random_range(0..h) as i64,
            );
            let r = (self.rng.random_range(2.0..6.0f32) * h as f32 / 160.0).max(1.0) as i64;
            let mut mask = Vec::new();
            for y in (cy - r).max(0)..=(cy + r).min(h as i64 - 1) {
                for x in (cx - r).max(0)..=(cx + r).min(w as i64 - 1) {
                    if (x - cx).pow(2) + (y - cy).pow(2) <= r * r {
                        mask.push((y as usize * w + x as usize) as u32);
                    }
                }
            }
            let t = self.config.threshold;
            let confidence = self.rng.random_range(t..=(t + 0.3).min(1.0));
            let bbox = mask_bbox(&mask, w).unwrap_or([0; 4]);
            out.items.push(Detection {
                category,
                confidence,
                bbox,
                mask,
            });
        }
    }
}

impl SimPerception for SimDetector {
    fn detect(
        &mut self,
        frame: &SimFrame<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()> {
        let truth = &frame.truth;
        let mut seen = std::mem::take(&mut self.truth);
        let ids = instance_masks(truth, vocabulary, &mut self.slots, &mut seen);
        out.reset(seen.height, seen.width);
        self.sources.clear();
        for (id, det) in ids.iter().zip(seen.items.iter_mut()) {
            let silhouette = self.renderer.silhouette(truth.scene, &truth.camera, *id);
            let (quality, n, v, d) = self.quality(truth, &frame.depth.data, &det.mask, silhouette);
            let confidence =
                (quality + self.config.confidence_noise * self.normal()).clamp(0.0, 1.0);
            let confused = self.rng.random::<f32>() < self.config.confusion_rate;
            let category = match look_alike(det.category) {
                Some(other) if confused => other,
                _ => det.category,
            };
            let reported = confidence >= self.config.threshold && vocabulary.contains(category);
            self.sources.push(Source {
                instance: *id,
                category: det.category,
                visible_pixels: n,
                visible_fraction: v,
                distance_m: d,
                quality,
                confidence,
                reported,
            });
            if reported {
                let mut mask = std::mem::take(&mut det.mask);
                self.perturb_mask(&mut mask, seen.width, seen.height);
                if let Some(bbox) = mask_bbox(&mask, seen.width) {
                    out.items.push(Detection {
                        category,
                        confidence,
                        bbox,
                        mask,
                    });
                }
            }
        }
        self.truth = seen;
        self.add_false_positives(vocabulary, out);
        Ok(())
    }

    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }
}

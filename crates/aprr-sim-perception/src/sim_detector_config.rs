//! Parameters of the simulated detector (`configs/sim_detector.toml`).

use aprr_perception::{PerceptionError, PerceptionResult};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The simulated detector's model (see `SimDetector`). Defaults are ours, calibrated on `train`
/// homes with `aprr calibrate-detector` towards the figures docs/RESULTS.md states (a good
/// fine-tuned open-vocabulary detector on small objects).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimDetectorConfig {
    /// Confidence threshold below which detections are dropped (0.5, the paper's best; 0.3 ablation).
    pub threshold: f32,
    /// The detector's identity: its persistent errors (confusability, view errors, background
    /// spots) are hashes of this seed, the home and the instance (ours: 0).
    pub seed: u64,
    /// Visible pixels (counted at 160x120) at which the pixel factor reaches 1 - 1/e (ours: 40).
    pub pixel_scale: f32,
    /// Exponent of the visible-fraction factor `visible_fraction^k` (ours: 1.5).
    pub visible_exponent: f32,
    /// Distance at which the distance factor falls to 1/e, metres (ours: 12).
    pub distance_scale_m: f32,
    /// Loss of quality at the frame corner, `1 - k (angle / corner angle)^2` (ours: 0.3).
    pub angle_falloff: f32,
    /// Standard deviation of the confidence error that belongs to the instance and the view
    /// (smooth over the viewpoint: looking again from nearby repeats it) (ours: 0.12).
    pub view_noise: f32,
    /// Standard deviation of the confidence error drawn afresh every frame (ours: 0.04).
    pub frame_noise: f32,
    /// Lattice points of the view error around an instance (8: one per 45 deg).
    pub view_azimuth_bins: u32,
    /// Distance between lattice rows of the view error, metres (ours: 1.5).
    pub view_distance_m: f32,
    /// Mean share of views in which an instance that has a look-alike category is taken for the
    /// look-alike; each instance has its own persistent share, Beta(1, b)-distributed with this
    /// mean (ours: 0.15).
    pub confusion_rate: f32,
    /// Confidence of a confused view relative to a correct one, `k * quality` (ours: 0.8).
    pub look_alike_confidence: f32,
    /// Mean transient false positives per frame at threshold 0.5 (Poisson); at threshold t the
    /// mean is this times `exp((0.5 - t) / false_positive_confidence_scale)` (ours: 0.03).
    pub false_positives_per_frame: f32,
    /// Scale of the exponential confidence distribution of all false positives (transient and
    /// background spots): lowering the threshold by this multiplies them by e (ours: 0.12).
    pub false_positive_confidence_scale: f32,
    /// Mean background spots per receptacle (Poisson): persistent points on its surfaces that
    /// fire as the goal object whenever seen with enough confidence (ours: 0.5).
    pub background_spots_per_receptacle: f32,
    /// Probability that a mask boundary pixel is flipped (dropped from, or added outside, the mask) (ours: 0.3).
    pub mask_boundary_flip: f32,
}

impl Default for SimDetectorConfig {
    fn default() -> Self {
        Self {
            threshold: 0.5,
            seed: 0,
            pixel_scale: 40.0,
            visible_exponent: 1.5,
            distance_scale_m: 12.0,
            angle_falloff: 0.3,
            view_noise: 0.12,
            frame_noise: 0.04,
            view_azimuth_bins: 8,
            view_distance_m: 1.5,
            confusion_rate: 0.15,
            look_alike_confidence: 0.8,
            false_positives_per_frame: 0.03,
            false_positive_confidence_scale: 0.12,
            background_spots_per_receptacle: 0.5,
            mask_boundary_flip: 0.3,
        }
    }
}

impl SimDetectorConfig {
    /// Reads a TOML file (and the `base` files it names); missing fields take their defaults, unknown fields are errors.
    pub fn from_toml_file(path: &Path) -> PerceptionResult<Self> {
        let c: Self = aprr_config::load_toml(path).map_err(|e| PerceptionError::Config {
            field: e.path().to_string(),
            message: e.message().to_string(),
        })?;
        c.validate().map_err(|e| PerceptionError::Config {
            field: path.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(c)
    }

    /// Checks every field's range.
    pub fn validate(&self) -> PerceptionResult<()> {
        let checks = [
            ("threshold", self.threshold, 0.0, 1.0),
            ("pixel_scale", self.pixel_scale, 1e-3, 1e6),
            ("visible_exponent", self.visible_exponent, 0.0, 10.0),
            ("distance_scale_m", self.distance_scale_m, 1e-3, 1e4),
            ("angle_falloff", self.angle_falloff, 0.0, 1.0),
            ("view_noise", self.view_noise, 0.0, 1.0),
            ("frame_noise", self.frame_noise, 0.0, 1.0),
            (
                "view_azimuth_bins",
                self.view_azimuth_bins as f32,
                1.0,
                360.0,
            ),
            ("view_distance_m", self.view_distance_m, 0.01, 100.0),
            ("confusion_rate", self.confusion_rate, 0.0, 1.0),
            (
                "look_alike_confidence",
                self.look_alike_confidence,
                0.0,
                1.0,
            ),
            (
                "false_positives_per_frame",
                self.false_positives_per_frame,
                0.0,
                100.0,
            ),
            (
                "false_positive_confidence_scale",
                self.false_positive_confidence_scale,
                0.01,
                1.0,
            ),
            (
                "background_spots_per_receptacle",
                self.background_spots_per_receptacle,
                0.0,
                20.0,
            ),
            ("mask_boundary_flip", self.mask_boundary_flip, 0.0, 1.0),
        ];
        for (field, v, lo, hi) in checks {
            if !(v.is_finite() && v >= lo && v <= hi) {
                return Err(PerceptionError::Config {
                    field: field.into(),
                    message: format!("is {v}, expected {lo}..={hi}"),
                });
            }
        }
        Ok(())
    }
}

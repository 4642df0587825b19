//! Parameters of the simulated detector (`configs/sim_detector.toml`).

use aprr_perception::{PerceptionError, PerceptionResult};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The simulated detector's model (see `SimDetector`). Defaults are ours, calibrated with
/// `aprr calibrate-detector` so that recall and confidence behave like a fine-tuned open-vocabulary
/// detector on small objects.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SimDetectorConfig {
    /// Confidence threshold below which detections are dropped (0.5, the paper's best; 0.3 ablation).
    pub threshold: f32,
    /// Visible pixels (counted at 160x120) at which the pixel factor reaches 1 - 1/e (ours: 40).
    pub pixel_scale: f32,
    /// Exponent of the visible-fraction factor `visible_fraction^k` (ours: 1.5).
    pub visible_exponent: f32,
    /// Distance at which the distance factor falls to 1/e, metres (ours: 12).
    pub distance_scale_m: f32,
    /// Loss of quality at the frame corner, `1 - k (angle / corner angle)^2` (ours: 0.3).
    pub angle_falloff: f32,
    /// Standard deviation of the confidence noise (ours: 0.1).
    pub confidence_noise: f32,
    /// Probability that an instance with a look-alike category is reported as the look-alike (ours: 0.05).
    pub confusion_rate: f32,
    /// Mean number of false-positive detections per frame, Poisson (ours: 0.05).
    pub false_positives_per_frame: f32,
    /// Probability that a mask boundary pixel is flipped (dropped from, or added outside, the mask) (ours: 0.3).
    pub mask_boundary_flip: f32,
}

impl Default for SimDetectorConfig {
    fn default() -> Self {
        Self {
            threshold: 0.5,
            pixel_scale: 40.0,
            visible_exponent: 1.5,
            distance_scale_m: 12.0,
            angle_falloff: 0.3,
            confidence_noise: 0.1,
            confusion_rate: 0.05,
            false_positives_per_frame: 0.05,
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
            ("confidence_noise", self.confidence_noise, 0.0, 1.0),
            ("confusion_rate", self.confusion_rate, 0.0, 1.0),
            (
                "false_positives_per_frame",
                self.false_positives_per_frame,
                0.0,
                100.0,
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

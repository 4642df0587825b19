//! The detector trait and its input.

use crate::detection::Detections;
use crate::error::{PerceptionError, PerceptionResult};
use crate::vocabulary::Vocabulary;
use aprr_types::{DepthImage, RgbImage};
use std::str::FromStr;

/// What a detector sees: the frame.
#[derive(Clone, Copy, Debug)]
pub struct DetectorInput<'a> {
    /// Colour, `[H, W, 3]`.
    pub rgb: &'a RgbImage,
    /// Depth, `[H, W]` metres.
    pub depth: &'a DepthImage,
}

/// A detector: a frame and a vocabulary in, detections out.
pub trait Detector: Send {
    /// Detects the vocabulary's categories in `input`, replacing the contents of `out`.
    fn detect(
        &mut self,
        input: &DetectorInput<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()>;

    /// Starts a new episode; seeded detectors restart their random stream from `seed`.
    fn reset(&mut self, seed: u64) {
        let _ = seed;
    }
}

/// The perception modes of the paper's tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum PerceptionMode {
    /// Ground-truth masks (the paper's GT rows).
    Gt,
    /// The simulated detector (the paper's YW*+S2 rows).
    SimDetector,
    /// An ONNX model (feature `onnx`).
    Onnx,
}

impl PerceptionMode {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            PerceptionMode::Gt => "gt",
            PerceptionMode::SimDetector => "sim-detector",
            PerceptionMode::Onnx => "onnx",
        }
    }
}

impl FromStr for PerceptionMode {
    type Err = PerceptionError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "gt" => Ok(PerceptionMode::Gt),
            "sim-detector" => Ok(PerceptionMode::SimDetector),
            "onnx" => Ok(PerceptionMode::Onnx),
            _ => Err(PerceptionError::UnknownMode(s.into())),
        }
    }
}

//! Builds the perception of a mode: the one factory of evaluation and training.

use crate::gt_detector::GtDetector;
use crate::sim_detector::SimDetector;
use crate::sim_detector_config::SimDetectorConfig;
use crate::sim_perception::SimPerception;
use aprr_perception::{PerceptionError, PerceptionMode, PerceptionResult};
use std::path::PathBuf;

/// How to perceive.
#[derive(Clone, Debug, PartialEq)]
pub struct PerceptionConfig {
    /// The mode.
    pub mode: PerceptionMode,
    /// The simulated detector's parameters (`sim-detector`).
    pub sim_detector: SimDetectorConfig,
    /// ONNX model and class-list files and the input size (`onnx`).
    pub onnx_model: Option<(PathBuf, PathBuf, usize)>,
}

impl PerceptionConfig {
    /// `mode` with the default simulated detector and no ONNX model.
    pub fn of_mode(mode: PerceptionMode) -> Self {
        Self {
            mode,
            sim_detector: SimDetectorConfig::default(),
            onnx_model: None,
        }
    }
}

/// A fresh detector of `config`'s mode; seeded detectors get `reset(seed)` per episode.
pub fn make_perception(config: &PerceptionConfig) -> PerceptionResult<Box<dyn SimPerception>> {
    match config.mode {
        PerceptionMode::Gt => Ok(Box::new(GtDetector::new())),
        PerceptionMode::SimDetector => {
            Ok(Box::new(SimDetector::new(config.sim_detector.clone(), 0)?))
        }
        PerceptionMode::Onnx => onnx_detector(config),
    }
}

#[cfg(feature = "onnx")]
fn onnx_detector(config: &PerceptionConfig) -> PerceptionResult<Box<dyn SimPerception>> {
    let (model, classes, size) =
        config
            .onnx_model
            .clone()
            .ok_or_else(|| PerceptionError::Config {
                field: "onnx".into(),
                message: "the onnx perception needs a model: --onnx-model FILE --onnx-classes FILE"
                    .into(),
            })?;
    let d = aprr_perception::OnnxDetector::load_with_class_file(
        &model,
        &classes,
        size,
        Default::default(),
    )?;
    Ok(Box::new(crate::sim_perception::ImageDetector(Box::new(d))))
}

#[cfg(not(feature = "onnx"))]
fn onnx_detector(_: &PerceptionConfig) -> PerceptionResult<Box<dyn SimPerception>> {
    Err(PerceptionError::Config {
        field: "onnx".into(),
        message: "the onnx perception is not built in: rebuild with `cargo build --release --features onnx` (the aprr binary; `aprr-eval/onnx` for the library)".into(),
    })
}

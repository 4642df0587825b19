//! Builds the detector of a perception mode.

use crate::error::{EvalError, EvalResult};
use aprr_perception::{Detector, GtDetector, PerceptionMode, SimDetector, SimDetectorConfig};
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

/// A fresh detector of `config`'s mode; seeded detectors get `reset(seed)` per episode.
pub fn make_detector(config: &PerceptionConfig) -> EvalResult<Box<dyn Detector>> {
    match config.mode {
        PerceptionMode::Gt => Ok(Box::new(GtDetector::new())),
        PerceptionMode::SimDetector => {
            Ok(Box::new(SimDetector::new(config.sim_detector.clone(), 0)?))
        }
        PerceptionMode::Onnx => onnx_detector(config),
    }
}

#[cfg(feature = "onnx")]
fn onnx_detector(config: &PerceptionConfig) -> EvalResult<Box<dyn Detector>> {
    let (model, classes, size) = config.onnx_model.clone().ok_or_else(|| {
        EvalError::Invalid(
            "the onnx perception needs a model: --onnx-model FILE --onnx-classes FILE".into(),
        )
    })?;
    let d = aprr_perception::OnnxDetector::load_with_class_file(
        &model,
        &classes,
        size,
        Default::default(),
    )?;
    Ok(Box::new(d))
}

#[cfg(not(feature = "onnx"))]
fn onnx_detector(_: &PerceptionConfig) -> EvalResult<Box<dyn Detector>> {
    Err(EvalError::Invalid(
        "the onnx perception is not built in: rebuild with `--features onnx`".into(),
    ))
}

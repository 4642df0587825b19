//! Perception: from a frame and the goal vocabulary to per-instance masks, boxes, categories and
//! confidences (SPEC section 4).
//!
//! Three detectors sit behind one [`Detector`] trait: [`GtDetector`] (the simulator's instance
//! masks, confidence 1: the paper's GT rows), [`SimDetector`] (a seeded stand-in for fine-tuned
//! YOLO-World + SAM2 whose recall and confidence depend on visible pixels, occlusion, distance
//! and viewing angle) and, with the `onnx` feature, `OnnxDetector` (a real YOLOv8-seg export run
//! by tract). Only `gt` and `sim-detector` read the simulator's ground truth, and only through
//! [`DetectorInput::truth`].

mod calibration;
mod detection;
mod detector;
mod error;
mod gt_detector;
mod look_alikes;
mod sim_detector;
mod sim_detector_config;
mod vocabulary;
mod yolo_decode;

#[cfg(feature = "onnx")]
mod onnx_detector;

pub use calibration::{Bin, Calibration, FRACTION_BINS, PIXEL_BINS, calibrate};
pub use detection::{Detection, Detections, box_iou, mask_iou};
pub use detector::{Detector, DetectorInput, PerceptionMode};
pub use error::{PerceptionError, PerceptionResult};
pub use gt_detector::GtDetector;
pub use look_alikes::look_alike;
pub use sim_detector::{SimDetector, Source};
pub use sim_detector_config::SimDetectorConfig;
pub use vocabulary::{Category, GoalRole, Vocabulary};
pub use yolo_decode::{
    Letterbox, RawDetection, YoloDecodeConfig, assemble_mask, decode_yolo_seg, nms,
};

#[cfg(feature = "onnx")]
pub use onnx_detector::OnnxDetector;

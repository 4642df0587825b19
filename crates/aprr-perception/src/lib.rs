//! Perception: from a frame and the goal vocabulary to per-instance masks, boxes, categories and
//! confidences (TASK.md section 4).
//!
//! This crate is the robot's side of perception and does not depend on the simulator: the
//! [`Detector`] trait for image detectors (a frame in, detections out), the detections and the
//! goal vocabulary every later stage reads, YOLOv8-seg decoding and, with the `onnx` feature,
//! `OnnxDetector` (a real YOLOv8-seg export run by tract). The detectors that simulate from the
//! simulator's ground truth (`gt`, `sim-detector`) live in `aprr-sim-perception`.

mod detection;
mod detector;
mod error;
mod vocabulary;
mod yolo_decode;

#[cfg(feature = "onnx")]
mod onnx_detector;

pub use detection::{Detection, Detections, box_iou, mask_bbox, mask_iou};
pub use detector::{Detector, DetectorInput, PerceptionMode};
pub use error::{PerceptionError, PerceptionResult};
pub use vocabulary::{Category, GoalRole, Vocabulary};
pub use yolo_decode::{
    Letterbox, RawDetection, YoloDecodeConfig, assemble_mask, decode_yolo_seg, nms,
};

#[cfg(feature = "onnx")]
pub use onnx_detector::OnnxDetector;

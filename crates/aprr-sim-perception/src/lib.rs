//! Perception inside the simulator (TASK.md section 4; docs/TASK.md): the detectors that simulate
//! from the frame's ground truth, [`GtDetector`] (the simulator's instance masks, confidence 1:
//! the paper's GT rows) and [`SimDetector`] (a seeded stand-in for fine-tuned YOLO-World + SAM2
//! whose recall and confidence depend on visible pixels, occlusion, distance and viewing angle),
//! behind the [`SimPerception`] trait together with any image [`aprr_perception::Detector`]
//! (which ignores the truth); the detector's calibration; and [`make_perception`], the one
//! factory evaluation and training build their perception with.
//!
//! **Invariant:** this is the only perception crate that depends on the simulator. The map and
//! the agents depend on `aprr-perception` (detections, vocabulary, the image-detector trait) and
//! never see ground truth.

mod calibration;
mod gt_detector;
mod look_alikes;
mod perception_factory;
mod pose_viewer;
mod scene_errors;
mod sim_detector;
mod sim_detector_config;
mod sim_perception;
mod view_field;

pub use calibration::{
    Bin, Calibration, Correlation, DISTANCE_BANDS, FRACTION_BINS, MIN_TARGET_PIXELS, PIXEL_BINS,
    THRESHOLDS, ThresholdRow, calibrate,
};
pub use gt_detector::GtDetector;
pub use look_alikes::look_alike;
pub use perception_factory::{PerceptionConfig, make_perception};
pub use pose_viewer::PoseViewer;
pub use scene_errors::BackgroundSpot;
pub use sim_detector::{FalsePositive, SIM_DETECTOR_VERSION, SimDetector, Source};
pub use sim_detector_config::SimDetectorConfig;
pub use sim_perception::{ImageDetector, SimFrame, SimPerception};
pub use view_field::{Lattice, View, field as view_field};

//! The data-collection half of the paper's detector pipeline (Sec. 3.3): frames gathered by
//! frontier-based exploration on the benchmark's `train` homes (never val), labelled with the
//! simulator's instance masks, written in a form an off-the-shelf trainer reads as it is
//! (ultralytics YOLO-seg, or COCO instances for mmdetection / detectron2). A detector fine-tuned
//! on them and exported to ONNX runs through the `onnx` perception mode (README, "Fine-tuning a
//! detector on the simulator's frames").

mod collection;
mod error;
mod label;
mod label_format;
mod polygon;

pub use collection::{CollectConfig, CollectSummary, CollectedFrame, collect, episode_frames};
pub use error::{CollectError, CollectResult};
pub use label::{Label, class_names, class_of};
pub use label_format::{LabelFormat, coco_annotations, yolo_seg_lines};
pub use polygon::{Ring, joined, mask_rings, rasterise};

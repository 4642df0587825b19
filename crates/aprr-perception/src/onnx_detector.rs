//! The `onnx` detector: a YOLOv8-seg (or YOLO-World-seg) ONNX export run by tract-onnx, a pure-Rust
//! runtime (feature `onnx`). Letterbox pre-processing, box + class + mask-coefficient decoding,
//! per-class NMS and prototype masks at the frame's resolution (`yolo_decode`).

use crate::detection::{Detection, Detections, mask_bbox};
use crate::detector::{Detector, DetectorInput};
use crate::error::{PerceptionError, PerceptionResult};
use crate::vocabulary::{Category, Vocabulary};
use crate::yolo_decode::{Letterbox, YoloDecodeConfig, assemble_mask, decode_yolo_seg};
use aprr_types::{ObjectCategory, ReceptacleCategory};
use std::path::Path;
use tract_onnx::prelude::*;

type Plan = TypedRunnableModel<TypedModel>;

/// A YOLOv8-seg ONNX model as a detector.
pub struct OnnxDetector {
    plan: Plan,
    size: usize,
    classes: Vec<Option<Category>>,
    decode: YoloDecodeConfig,
    input: Vec<f32>,
}

impl std::fmt::Debug for OnnxDetector {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OnnxDetector")
            .field("size", &self.size)
            .field("classes", &self.classes)
            .finish()
    }
}

/// The OVMM category of a model class name (objects first), `None` for names outside OVMM.
fn category_of_name(name: &str) -> Option<Category> {
    ObjectCategory::from_name(name)
        .map(Category::Object)
        .or_else(|| ReceptacleCategory::from_name(name).map(Category::Receptacle))
}

impl OnnxDetector {
    /// Loads `path`, a model whose input is `[1, 3, size, size]` RGB in [0, 1] and whose outputs
    /// are YOLOv8-seg's `[1, 4 + classes + masks, anchors]` and `[1, masks, mh, mw]`.
    /// `class_names` name the model's classes in order; those outside OVMM are never reported.
    pub fn load(
        path: &Path,
        size: usize,
        class_names: &[String],
        decode: YoloDecodeConfig,
    ) -> PerceptionResult<Self> {
        let err = |message: String| PerceptionError::Model {
            path: path.display().to_string(),
            message,
        };
        if !path.is_file() {
            return Err(err("no such file".into()));
        }
        if size == 0 || size > 4096 {
            return Err(err(format!("input size {size} is out of range 1..=4096")));
        }
        let plan = tract_onnx::onnx()
            .model_for_path(path)
            .and_then(|m| m.with_input_fact(0, f32::fact([1, 3, size, size]).into()))
            .and_then(|m| m.into_optimized())
            .and_then(|m| m.into_runnable())
            .map_err(|e| {
                err(format!(
                    "cannot load as a [1, 3, {size}, {size}] model: {e:#}"
                ))
            })?;
        let classes = class_names
            .iter()
            .map(|n| category_of_name(n.trim()))
            .collect();
        Ok(Self {
            plan,
            size,
            classes,
            decode,
            input: Vec::new(),
        })
    }

    /// Loads a model and its class list (one name per line).
    pub fn load_with_class_file(
        path: &Path,
        classes: &Path,
        size: usize,
        decode: YoloDecodeConfig,
    ) -> PerceptionResult<Self> {
        let text = std::fs::read_to_string(classes).map_err(|e| PerceptionError::Model {
            path: classes.display().to_string(),
            message: e.to_string(),
        })?;
        let names: Vec<String> = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty())
            .map(String::from)
            .collect();
        Self::load(path, size, &names, decode)
    }

    /// Runs the network on `rgb`, returning the raw output tensors (data, shape).
    pub fn run_raw(
        &mut self,
        rgb: &aprr_types::RgbImage,
    ) -> PerceptionResult<Vec<(Vec<f32>, Vec<usize>)>> {
        let lb = Letterbox::new(rgb.height, rgb.width, self.size);
        lb.apply(rgb, &mut self.input);
        let model_err = |e: TractError| PerceptionError::Model {
            path: "onnx model".into(),
            message: format!("{e:#}"),
        };
        let tensor =
            Tensor::from_shape(&[1, 3, self.size, self.size], &self.input).map_err(model_err)?;
        let outputs = self.plan.run(tvec!(tensor.into())).map_err(model_err)?;
        outputs
            .iter()
            .map(|t| {
                let view = t.to_array_view::<f32>().map_err(model_err)?;
                Ok((view.iter().copied().collect(), view.shape().to_vec()))
            })
            .collect()
    }
}

impl Detector for OnnxDetector {
    fn detect(
        &mut self,
        input: &DetectorInput<'_>,
        vocabulary: &Vocabulary,
        out: &mut Detections,
    ) -> PerceptionResult<()> {
        let (h, w) = (input.rgb.height, input.rgb.width);
        if input.rgb.data.len() != h * w * 3 || h == 0 || w == 0 {
            return Err(PerceptionError::Shape {
                what: "RGB frame".into(),
                got: vec![h, w, input.rgb.data.len()],
                expected: "[H, W, 3] bytes, H, W > 0".into(),
            });
        }
        let outputs = self.run_raw(input.rgb)?;
        let [(preds, pshape), (protos, proto_shape)] = &outputs[..] else {
            return Err(PerceptionError::Shape {
                what: "model outputs".into(),
                got: vec![outputs.len()],
                expected: "2 outputs (predictions, prototypes)".into(),
            });
        };
        let &[1, nm, mh, mw] = &proto_shape[..] else {
            return Err(PerceptionError::Shape {
                what: "mask prototypes".into(),
                got: proto_shape.clone(),
                expected: "[1, masks, mh, mw]".into(),
            });
        };
        let decode = YoloDecodeConfig {
            num_masks: nm,
            ..self.decode.clone()
        };
        let raw = decode_yolo_seg(preds, pshape, &decode)?;
        let lb = Letterbox::new(h, w, self.size);
        out.reset(h, w);
        for d in raw {
            let Some(Some(category)) = self.classes.get(d.class).copied() else {
                continue;
            };
            if !vocabulary.contains(category) {
                continue;
            }
            let mask = assemble_mask(&d, protos, [nm, mh, mw], &lb);
            if let Some(bbox) = mask_bbox(&mask, w) {
                out.items.push(Detection {
                    category,
                    confidence: d.score,
                    bbox,
                    mask,
                });
            }
        }
        Ok(())
    }
}

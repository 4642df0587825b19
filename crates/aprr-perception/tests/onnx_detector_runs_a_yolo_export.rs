//! The ONNX detector end to end on the tiny YOLOv8-seg-shaped model the repository carries
//! (`scripts/make_test_yolo_onnx.py`): shapes, decoding, NMS and masks; errors for bad models.
#![cfg(feature = "onnx")]

use aprr_perception::{
    Category, Detections, Detector, DetectorInput, OnnxDetector, Vocabulary, YoloDecodeConfig,
    box_iou,
};
use aprr_types::{DepthImage, Goal, ObjectCategory, ReceptacleCategory, RgbImage};
use std::path::PathBuf;

fn model_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/test")
}

fn detector(threshold: f32) -> OnnxDetector {
    let dir = model_dir();
    let decode = YoloDecodeConfig {
        score_threshold: threshold,
        ..Default::default()
    };
    OnnxDetector::load_with_class_file(
        &dir.join("tiny_yolov8_seg.onnx"),
        &dir.join("tiny_yolov8_seg.classes.txt"),
        64,
        decode,
    )
    .unwrap()
}

fn frame() -> RgbImage {
    let mut rgb = RgbImage::new(160, 120);
    for (i, v) in rgb.data.iter_mut().enumerate() {
        *v = ((i * 37 + i / 360 * 11) % 256) as u8;
    }
    rgb
}

#[test]
fn raw_outputs_have_the_yolov8_seg_shapes() {
    let out = detector(0.25).run_raw(&frame()).unwrap();
    assert_eq!(out.len(), 2);
    assert_eq!(out[0].1, vec![1, 11, 1024]);
    assert_eq!(out[1].1, vec![1, 4, 16, 16]);
}

#[test]
fn detections_are_decoded_suppressed_and_masked_at_frame_resolution() {
    let goal = Goal {
        object: ObjectCategory::from_name("cup").unwrap(),
        start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
        goal_receptacle: ReceptacleCategory::from_name("sink").unwrap(),
    };
    let vocab = Vocabulary::for_goal(goal);
    let (rgb, depth) = (frame(), DepthImage::new(160, 120));
    let mut det = detector(0.5);
    let mut out = Detections::default();
    det.detect(
        &DetectorInput {
            rgb: &rgb,
            depth: &depth,
        },
        &vocab,
        &mut out,
    )
    .unwrap();
    assert_eq!((out.height, out.width), (160, 120));
    assert!(
        !out.items.is_empty(),
        "random weights still score some anchors above 0.5"
    );
    for d in &out.items {
        // `bowl` is not in this goal's vocabulary, so only cups and tables come out.
        assert!(matches!(
            d.category,
            Category::Object(_) | Category::Receptacle(_)
        ));
        assert_ne!(d.category.name(), "bowl");
        assert!(d.confidence >= 0.5 && d.confidence <= 1.0);
        assert!(d.mask.iter().all(|&p| (p as usize) < 160 * 120));
        assert!(
            d.mask.windows(2).all(|w| w[0] < w[1]),
            "sorted, unique pixels"
        );
        assert!(d.bbox[2] < 120 && d.bbox[3] < 160);
    }
    // NMS: no two kept detections of one class overlap by more than the IoU threshold (the box
    // IoU of the masks' tight boxes is a lower bound check here).
    for (i, a) in out.items.iter().enumerate() {
        for b in &out.items[i + 1..] {
            if a.category == b.category {
                assert!(
                    box_iou(a.bbox, b.bbox) < 0.99,
                    "duplicate detections survived NMS"
                );
            }
        }
    }
    // Deterministic: the same frame gives the same detections.
    let mut again = Detections::default();
    det.detect(
        &DetectorInput {
            rgb: &rgb,
            depth: &depth,
        },
        &vocab,
        &mut again,
    )
    .unwrap();
    assert_eq!(out, again);
}

#[test]
fn missing_files_and_wrong_input_shapes_are_clear_errors() {
    let dir = model_dir();
    let e = OnnxDetector::load(&dir.join("nope.onnx"), 64, &[], YoloDecodeConfig::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("nope.onnx") && e.contains("no such file"), "{e}");
    // The model's convolutions and reshape only fit a 64x64 input.
    let e = OnnxDetector::load(
        &dir.join("tiny_yolov8_seg.onnx"),
        96,
        &[],
        YoloDecodeConfig::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("[1, 3, 96, 96]"), "{e}");
    let e = OnnxDetector::load(
        &dir.join("tiny_yolov8_seg.classes.txt"),
        64,
        &[],
        YoloDecodeConfig::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("tiny_yolov8_seg.classes.txt"), "{e}");
}

//! The two label formats an off-the-shelf trainer reads as they are: ultralytics' YOLO-seg (one
//! text file per image, `class x1 y1 x2 y2 ...` normalised to [0, 1], one polygon per instance)
//! and COCO instances JSON (mmdetection, detectron2: polygons per instance, `[x, y, w, h]` boxes).

use crate::error::{CollectResult, io_error};
use crate::label::{Label, class_names};
use crate::polygon::{joined, mask_rings};
use aprr_types::{ObjectCategory, RgbImage};
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// A label format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum LabelFormat {
    /// ultralytics YOLO segmentation: `images/SUBSET/N.png`, `labels/SUBSET/N.txt`, `data.yaml`.
    YoloSeg,
    /// COCO instances: `images/SUBSET/N.png`, `annotations/instances_SUBSET.json`.
    Coco,
}

impl LabelFormat {
    /// The name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            LabelFormat::YoloSeg => "yolo-seg",
            LabelFormat::Coco => "coco",
        }
    }
}

/// One YOLO-seg label line per instance: the rings of its components joined into one polygon.
pub fn yolo_seg_lines(labels: &[Label], width: usize, height: usize) -> String {
    let mut out = String::new();
    for l in labels {
        let rings = mask_rings(&l.mask, width);
        if rings.is_empty() {
            continue;
        }
        let _ = write!(out, "{}", l.class);
        for [x, y] in joined(&rings) {
            let _ = write!(out, " {:.6} {:.6}", x / width as f32, y / height as f32);
        }
        out.push('\n');
    }
    out
}

/// The COCO annotations of one image (`image_id`), numbered from `first_id`: one polygon per
/// instance (its rings joined, see `polygon.rs`), the box `[x, y, w, h]` and the mask's area.
pub fn coco_annotations(
    labels: &[Label],
    width: usize,
    image_id: u64,
    first_id: u64,
) -> Vec<serde_json::Value> {
    labels
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let rings = mask_rings(&l.mask, width);
            let segmentation: Vec<Vec<f32>> = if rings.is_empty() {
                Vec::new()
            } else {
                vec![joined(&rings).iter().flat_map(|&[x, y]| [x, y]).collect()]
            };
            let [x0, y0, x1, y1] = l.bbox;
            json!({
                "id": first_id + k as u64,
                "image_id": image_id,
                "category_id": l.class + 1,
                "segmentation": segmentation,
                "area": l.mask.len(),
                "bbox": [x0, y0, x1 - x0 + 1, y1 - y0 + 1],
                "iscrowd": 0,
            })
        })
        .collect()
}

/// COCO's category table (ids are class indices + 1).
pub fn coco_categories() -> Vec<serde_json::Value> {
    class_names()
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let kind = if i < ObjectCategory::COUNT {
                "object"
            } else {
                "receptacle"
            };
            json!({"id": i + 1, "name": name, "supercategory": kind})
        })
        .collect()
}

/// ultralytics' dataset file for `root` (absolute, as ultralytics resolves relative roots
/// against its own datasets folder).
pub fn yolo_data_yaml(root: &Path) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Written by `aprr collect`: frames of the benchmark's train homes only."
    );
    let _ = writeln!(
        s,
        "# `holdout` holds the last train homes, for the detector's own validation."
    );
    let _ = writeln!(s, "path: {}", root.display());
    let _ = writeln!(s, "train: images/train");
    let _ = writeln!(s, "val: images/holdout");
    let _ = writeln!(s, "names:");
    for (i, n) in class_names().iter().enumerate() {
        let _ = writeln!(s, "  {i}: {n}");
    }
    s
}

/// Writes an RGB frame as PNG.
pub fn write_png(path: &Path, img: &RgbImage) -> CollectResult<()> {
    aprr_eval::save_rgb(path, img)?;
    Ok(())
}

/// Writes text to `path` atomically.
pub fn write_text(path: &Path, text: &str) -> CollectResult<()> {
    aprr_run_dir::atomic_write(path, text.as_bytes()).map_err(io_error(path))
}

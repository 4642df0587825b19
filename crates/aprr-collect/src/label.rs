//! One labelled instance of a collected frame, and the class list the labels index.

use aprr_perception::{Category, Detection};
use aprr_types::{ObjectCategory, ReceptacleCategory};

/// The class list: every OVMM object category, then every receptacle category, in index order
/// (`classes.txt`, one name per line, is what the `onnx` perception's `--onnx-classes` reads).
pub fn class_names() -> Vec<&'static str> {
    ObjectCategory::all()
        .map(|c| c.name())
        .chain(ReceptacleCategory::all().map(|c| c.name()))
        .collect()
}

/// The class index of a category in [`class_names`].
pub fn class_of(c: Category) -> usize {
    match c {
        Category::Object(o) => o.index(),
        Category::Receptacle(r) => ObjectCategory::COUNT + r.index(),
    }
}

/// A labelled instance: its class, pixel mask (indices `r * width + c`) and box.
#[derive(Clone, Debug, PartialEq)]
pub struct Label {
    /// Index in [`class_names`].
    pub class: usize,
    /// Pixels of the visible instance.
    pub mask: Vec<u32>,
    /// Inclusive pixel box `[x0, y0, x1, y1]`.
    pub bbox: [u32; 4],
}

impl Label {
    /// The label of a ground-truth detection.
    pub fn of(d: &Detection) -> Self {
        Self {
            class: class_of(d.category),
            mask: d.mask.clone(),
            bbox: d.bbox,
        }
    }
}

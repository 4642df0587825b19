//! Detector output: per-instance masks, boxes, categories and confidences.

use crate::vocabulary::Category;

/// One detected instance.
#[derive(Clone, Debug, PartialEq)]
pub struct Detection {
    /// Predicted category.
    pub category: Category,
    /// Confidence in [0, 1].
    pub confidence: f32,
    /// Box `[x0, y0, x1, y1]` in pixels, inclusive (column, row).
    pub bbox: [u32; 4],
    /// Mask as sorted flat pixel indices `row * width + col`.
    pub mask: Vec<u32>,
}

/// All detections of one frame.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Detections {
    /// Frame height (pixels).
    pub height: usize,
    /// Frame width (pixels).
    pub width: usize,
    /// Detections, in a deterministic order.
    pub items: Vec<Detection>,
}

impl Detections {
    /// Clears the list for a frame of the given size, keeping allocations.
    pub fn reset(&mut self, height: usize, width: usize) {
        self.height = height;
        self.width = width;
        self.items.clear();
    }

    /// The most confident detection of `category`, if any.
    pub fn best(&self, category: Category) -> Option<&Detection> {
        self.items
            .iter()
            .filter(|d| d.category == category)
            .max_by(|a, b| a.confidence.total_cmp(&b.confidence))
    }
}

/// The tight box of a sorted pixel-index mask on a `width`-wide frame; `None` when empty.
pub fn mask_bbox(mask: &[u32], width: usize) -> Option<[u32; 4]> {
    let w = width as u32;
    let first = *mask.first()?;
    let mut b = [first % w, first / w, first % w, first / w];
    for &p in mask {
        let (x, y) = (p % w, p / w);
        b = [b[0].min(x), b[1].min(y), b[2].max(x), b[3].max(y)];
    }
    Some(b)
}

/// Intersection over union of two inclusive boxes.
pub fn box_iou(a: [u32; 4], b: [u32; 4]) -> f32 {
    let iw = (a[2].min(b[2]) as i64 - a[0].max(b[0]) as i64 + 1).max(0);
    let ih = (a[3].min(b[3]) as i64 - a[1].max(b[1]) as i64 + 1).max(0);
    let area = |r: [u32; 4]| ((r[2] - r[0] + 1) as i64) * ((r[3] - r[1] + 1) as i64);
    let inter = iw * ih;
    inter as f32 / (area(a) + area(b) - inter).max(1) as f32
}

/// Intersection over union of two sorted pixel-index masks.
pub fn mask_iou(a: &[u32], b: &[u32]) -> f32 {
    let (mut i, mut j, mut inter) = (0, 0, 0usize);
    while i < a.len() && j < b.len() {
        match a[i].cmp(&b[j]) {
            std::cmp::Ordering::Less => i += 1,
            std::cmp::Ordering::Greater => j += 1,
            std::cmp::Ordering::Equal => {
                inter += 1;
                i += 1;
                j += 1;
            }
        }
    }
    let union = a.len() + b.len() - inter;
    if union == 0 {
        0.0
    } else {
        inter as f32 / union as f32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ious_on_known_values() {
        assert_eq!(box_iou([0, 0, 1, 1], [0, 0, 1, 1]), 1.0);
        assert!((box_iou([0, 0, 1, 1], [1, 0, 2, 1]) - 2.0 / 6.0).abs() < 1e-6);
        assert_eq!(box_iou([0, 0, 0, 0], [5, 5, 6, 6]), 0.0);
        assert!((mask_iou(&[1, 2, 3], &[2, 3, 4, 5]) - 2.0 / 5.0).abs() < 1e-6);
        assert_eq!(mask_bbox(&[5, 6, 13], 4), Some([1, 1, 2, 3]));
    }
}

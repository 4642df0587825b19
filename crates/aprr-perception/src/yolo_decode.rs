//! YOLOv8-seg pre- and post-processing, independent of the runtime: letterbox resize, decoding of
//! the `[1, 4 + classes + masks, anchors]` prediction tensor (boxes as centre x, centre y, width,
//! height in input pixels; class scores after sigmoid; mask coefficients), per-class NMS, and
//! mask assembly from the `[1, masks, mh, mw]` prototypes to source-resolution pixel masks.

use crate::error::{PerceptionError, PerceptionResult};
use aprr_types::RgbImage;

/// Decoding thresholds (Ultralytics defaults).
#[derive(Clone, Debug, PartialEq)]
pub struct YoloDecodeConfig {
    /// Minimum class score kept (0.25).
    pub score_threshold: f32,
    /// IoU above which a lower-scored box of the same class is suppressed (0.45).
    pub iou_threshold: f32,
    /// Detections kept after NMS, most confident first (100).
    pub max_detections: usize,
    /// Mask coefficients per anchor (32).
    pub num_masks: usize,
}

impl Default for YoloDecodeConfig {
    fn default() -> Self {
        Self {
            score_threshold: 0.25,
            iou_threshold: 0.45,
            max_detections: 100,
            num_masks: 32,
        }
    }
}

/// One decoded detection, in letterboxed input pixels.
#[derive(Clone, Debug, PartialEq)]
pub struct RawDetection {
    /// Class index of the model.
    pub class: usize,
    /// Class score.
    pub score: f32,
    /// Box `[x0, y0, x1, y1]` in input pixels.
    pub bbox: [f32; 4],
    /// Mask coefficients (`num_masks`).
    pub coeffs: Vec<f32>,
}

/// A letterbox: the source image scaled to fit a square `size x size` input, centred, padded grey.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Letterbox {
    /// Input side (pixels).
    pub size: usize,
    /// Source rows.
    pub src_h: usize,
    /// Source columns.
    pub src_w: usize,
    /// Source-to-input scale.
    pub scale: f32,
    /// Left padding (input pixels).
    pub pad_x: f32,
    /// Top padding (input pixels).
    pub pad_y: f32,
}

impl Letterbox {
    /// The letterbox of a `src_h x src_w` image into a `size` square.
    pub fn new(src_h: usize, src_w: usize, size: usize) -> Self {
        let scale = (size as f32 / src_h as f32).min(size as f32 / src_w as f32);
        let pad_x = (size as f32 - src_w as f32 * scale) / 2.0;
        let pad_y = (size as f32 - src_h as f32 * scale) / 2.0;
        Self {
            size,
            src_h,
            src_w,
            scale,
            pad_x,
            pad_y,
        }
    }

    /// The `[3, size, size]` input tensor in [0, 1] (nearest-neighbour resize, pad 114/255).
    pub fn apply(&self, rgb: &RgbImage, out: &mut Vec<f32>) {
        let s = self.size;
        out.clear();
        out.resize(3 * s * s, 114.0 / 255.0);
        for y in 0..s {
            let sy = (y as f32 + 0.5 - self.pad_y) / self.scale;
            if sy < 0.0 || sy >= self.src_h as f32 {
                continue;
            }
            for x in 0..s {
                let sx = (x as f32 + 0.5 - self.pad_x) / self.scale;
                if sx < 0.0 || sx >= self.src_w as f32 {
                    continue;
                }
                let p = 3 * (sy as usize * rgb.width + sx as usize);
                for ch in 0..3 {
                    out[ch * s * s + y * s + x] = rgb.data[p + ch] as f32 / 255.0;
                }
            }
        }
    }

    /// Input pixel coordinates to source pixel coordinates.
    pub fn to_source(&self, x: f32, y: f32) -> (f32, f32) {
        ((x - self.pad_x) / self.scale, (y - self.pad_y) / self.scale)
    }
}

/// Decodes the prediction tensor `preds` of shape `[1, 4 + classes + masks, anchors]` into
/// detections above the score threshold, after per-class NMS.
pub fn decode_yolo_seg(
    preds: &[f32],
    shape: &[usize],
    config: &YoloDecodeConfig,
) -> PerceptionResult<Vec<RawDetection>> {
    let bad = || PerceptionError::Shape {
        what: "YOLO prediction tensor".into(),
        got: shape.to_vec(),
        expected: format!(
            "[1, 4 + classes + {}, anchors] with at least one class",
            config.num_masks
        ),
    };
    let &[1, channels, anchors] = shape else {
        return Err(bad());
    };
    if channels <= 4 + config.num_masks || preds.len() != channels * anchors {
        return Err(bad());
    }
    let classes = channels - 4 - config.num_masks;
    let at = |c: usize, a: usize| preds[c * anchors + a];
    let mut out = Vec::new();
    for a in 0..anchors {
        let (class, score) = (0..classes)
            .map(|k| (k, at(4 + k, a)))
            .fold((0, f32::NEG_INFINITY), |b, x| if x.1 > b.1 { x } else { b });
        if score < config.score_threshold {
            continue;
        }
        let (cx, cy, w, h) = (at(0, a), at(1, a), at(2, a), at(3, a));
        let coeffs = (0..config.num_masks)
            .map(|m| at(4 + classes + m, a))
            .collect();
        out.push(RawDetection {
            class,
            score,
            bbox: [cx - w / 2.0, cy - h / 2.0, cx + w / 2.0, cy + h / 2.0],
            coeffs,
        });
    }
    nms(&mut out, config.iou_threshold);
    out.truncate(config.max_detections);
    Ok(out)
}

fn iou(a: &[f32; 4], b: &[f32; 4]) -> f32 {
    let iw = (a[2].min(b[2]) - a[0].max(b[0])).max(0.0);
    let ih = (a[3].min(b[3]) - a[1].max(b[1])).max(0.0);
    let area = |r: &[f32; 4]| (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0);
    let inter = iw * ih;
    let union = area(a) + area(b) - inter;
    if union <= 0.0 { 0.0 } else { inter / union }
}

/// Per-class non-maximum suppression in place: sorted by score (ties by class, then position),
/// a box is dropped when it overlaps a kept box of its class by more than `iou_threshold`.
pub fn nms(dets: &mut Vec<RawDetection>, iou_threshold: f32) {
    dets.sort_by(|a, b| {
        b.score
            .total_cmp(&a.score)
            .then(a.class.cmp(&b.class))
            .then(a.bbox[0].total_cmp(&b.bbox[0]))
            .then(a.bbox[1].total_cmp(&b.bbox[1]))
    });
    let mut kept: Vec<RawDetection> = Vec::with_capacity(dets.len());
    for d in dets.drain(..) {
        if kept
            .iter()
            .all(|k| k.class != d.class || iou(&k.bbox, &d.bbox) <= iou_threshold)
        {
            kept.push(d);
        }
    }
    *dets = kept;
}

/// The source-resolution mask of `det` (sorted pixel indices): `sigmoid(coeffs . protos) > 0.5`,
/// sampled at each source pixel inside the detection's box. `protos` has shape
/// `[masks, mh, mw]` over the letterboxed input.
pub fn assemble_mask(
    det: &RawDetection,
    protos: &[f32],
    proto_shape: [usize; 3],
    lb: &Letterbox,
) -> Vec<u32> {
    let [nm, mh, mw] = proto_shape;
    let (x0, y0) = lb.to_source(det.bbox[0], det.bbox[1]);
    let (x1, y1) = lb.to_source(det.bbox[2], det.bbox[3]);
    let (c0, r0) = (x0.max(0.0) as usize, y0.max(0.0) as usize);
    let (c1, r1) = (
        (x1.ceil().max(0.0) as usize).min(lb.src_w),
        (y1.ceil().max(0.0) as usize).min(lb.src_h),
    );
    let mut mask = Vec::new();
    for r in r0..r1 {
        for c in c0..c1 {
            // Source pixel centre -> input pixel -> prototype cell.
            let ix = (c as f32 + 0.5) * lb.scale + lb.pad_x;
            let iy = (r as f32 + 0.5) * lb.scale + lb.pad_y;
            let px = ((ix / lb.size as f32 * mw as f32) as usize).min(mw - 1);
            let py = ((iy / lb.size as f32 * mh as f32) as usize).min(mh - 1);
            let logit: f32 = (0..nm.min(det.coeffs.len()))
                .map(|k| det.coeffs[k] * protos[k * mh * mw + py * mw + px])
                .sum();
            if logit > 0.0 {
                mask.push((r * lb.src_w + c) as u32);
            }
        }
    }
    mask
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A crafted prediction tensor: 2 classes, 2 masks, 5 anchors.
    fn crafted() -> (Vec<f32>, Vec<usize>) {
        let anchors = [
            // cx, cy, w, h, class0, class1, m0, m1
            [50.0, 50.0, 20.0, 20.0, 0.9, 0.1, 1.0, 0.0],
            [52.0, 51.0, 20.0, 20.0, 0.8, 0.1, 1.0, 0.0], // overlaps the first, same class: suppressed
            [52.0, 51.0, 20.0, 20.0, 0.1, 0.7, 0.0, 1.0], // same place, other class: kept
            [10.0, 10.0, 8.0, 8.0, 0.6, 0.0, 1.0, 0.0],   // elsewhere: kept
            [90.0, 90.0, 8.0, 8.0, 0.2, 0.1, 1.0, 0.0],   // below threshold
        ];
        let (ch, n) = (8, anchors.len());
        let mut t = vec![0.0; ch * n];
        for (a, v) in anchors.iter().enumerate() {
            for c in 0..ch {
                t[c * n + a] = v[c];
            }
        }
        (t, vec![1, ch, n])
    }

    #[test]
    fn decoding_and_nms_on_a_crafted_tensor() {
        let (t, shape) = crafted();
        let cfg = YoloDecodeConfig {
            num_masks: 2,
            ..Default::default()
        };
        let d = decode_yolo_seg(&t, &shape, &cfg).unwrap();
        let got: Vec<(usize, f32)> = d.iter().map(|d| (d.class, d.score)).collect();
        assert_eq!(got, vec![(0, 0.9), (1, 0.7), (0, 0.6)]);
        assert_eq!(d[0].bbox, [40.0, 40.0, 60.0, 60.0]);
        assert_eq!(d[0].coeffs, vec![1.0, 0.0]);
    }

    #[test]
    fn wrong_shapes_are_errors() {
        let cfg = YoloDecodeConfig::default();
        assert!(decode_yolo_seg(&[0.0; 10], &[1, 10], &cfg).is_err());
        assert!(
            decode_yolo_seg(&vec![0.0; 36 * 4], &[1, 36, 4], &cfg).is_err(),
            "no class channel"
        );
        let e = decode_yolo_seg(&[0.0; 5], &[1, 40, 2], &cfg)
            .unwrap_err()
            .to_string();
        assert!(e.contains("[1, 40, 2]"), "{e}");
    }

    #[test]
    fn letterbox_maps_back_and_masks_follow_the_prototypes() {
        // A 40 x 80 (h x w) source into a 64 input: scale 0.8, 16 px bands top and bottom.
        let lb = Letterbox::new(40, 80, 64);
        assert!((lb.scale - 0.8).abs() < 1e-6 && lb.pad_x == 0.0 && (lb.pad_y - 16.0).abs() < 1e-6);
        assert_eq!(lb.to_source(32.0, 32.0), (40.0, 20.0));
        // One prototype, 4x4 over the input, positive only in its left half.
        let protos: Vec<f32> = (0..16)
            .map(|i| if i % 4 < 2 { 1.0 } else { -1.0 })
            .collect();
        let det = RawDetection {
            class: 0,
            score: 1.0,
            bbox: [0.0, 16.0, 64.0, 48.0],
            coeffs: vec![1.0],
        };
        let mask = assemble_mask(&det, &protos, [1, 4, 4], &lb);
        assert_eq!(mask.len(), 40 * 40, "the left half of the source");
        assert!(mask.iter().all(|&p| (p % 80) < 40));
        let mut rgb = RgbImage::new(40, 80);
        rgb.data.fill(255);
        let mut input = Vec::new();
        lb.apply(&rgb, &mut input);
        assert_eq!(input.len(), 3 * 64 * 64);
        assert!(
            (input[10 * 64 + 5] - 114.0 / 255.0).abs() < 1e-6,
            "padding row"
        );
        assert_eq!(input[32 * 64 + 5], 1.0, "image row");
    }
}

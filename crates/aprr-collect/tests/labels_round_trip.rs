//! `aprr collect`'s labels round-trip: the written polygons (YOLO-seg and COCO) rasterise back
//! to the instance masks of the frames they came from (IoU > 0.9; exact for masks without
//! holes), and the boxes match the masks'.

use aprr_agent::AgentKind;
use aprr_collect::{
    CollectConfig, CollectedFrame, LabelFormat, Ring, class_names, collect, episode_frames,
    rasterise,
};
use aprr_perception::mask_iou;
use aprr_sim::{HomeLibrary, SimConfig};
use std::path::PathBuf;
use std::sync::Arc;

const FRAMES: u32 = 24;

fn config(format: LabelFormat, out: PathBuf) -> CollectConfig {
    CollectConfig {
        agent: AgentKind::Fbe,
        frames: FRAMES,
        every: 25,
        min_pixels: 4,
        seed: 3,
        holdout_homes: 4,
        format,
        out,
    }
}

/// A folder `name` not yet made, inside a scratch folder removed when the returned guard drops.
fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join(name);
    (root, d)
}

/// The frames `collect` writes, in order: the first FRAMES kept frames of episodes 0, 1, ...
fn expected(library: &Arc<HomeLibrary>, c: &CollectConfig) -> Vec<CollectedFrame> {
    let mut out = Vec::new();
    let mut k = 0;
    while out.len() < FRAMES as usize {
        out.extend(episode_frames(library, c, k).unwrap());
        k += 1;
    }
    out.truncate(FRAMES as usize);
    out
}

fn extent(rings: &[Ring]) -> [f32; 4] {
    let pts = rings.iter().flatten();
    let xs = pts.clone().map(|p| p[0]);
    let ys = pts.map(|p| p[1]);
    [
        xs.clone().fold(f32::INFINITY, f32::min),
        ys.clone().fold(f32::INFINITY, f32::min),
        xs.fold(f32::NEG_INFINITY, f32::max),
        ys.fold(f32::NEG_INFINITY, f32::max),
    ]
}

/// A label as read back: class, rings, and COCO's `[x, y, w, h]` box when the format has one.
type ReadLabel = (usize, Vec<Ring>, Option<[f32; 4]>);

fn check(frame: &CollectedFrame, labelled: &[ReadLabel]) {
    let (w, h) = (frame.rgb.width, frame.rgb.height);
    assert_eq!(
        labelled.len(),
        frame.labels.len(),
        "frame of home {} episode {} step {}",
        frame.home,
        frame.episode,
        frame.step
    );
    for (label, (class, rings, bbox)) in frame.labels.iter().zip(labelled) {
        assert_eq!(label.class, *class);
        let back = rasterise(rings, w, h);
        let score = mask_iou(&label.mask, &back);
        // The issue asks for IoU > 0.9; tracing along pixel edges makes it exact.
        assert!(score == 1.0, "class {} iou {score}", class_names()[*class]);
        let [x0, y0, x1, y1] = label.bbox.map(|v| v as f32);
        let e = extent(rings);
        for (a, b) in e.iter().zip([x0, y0, x1 + 1.0, y1 + 1.0]) {
            assert!(
                (a - b).abs() < 1e-3,
                "polygon extent {e:?} vs box {:?}",
                label.bbox
            );
        }
        if let Some(b) = bbox {
            assert_eq!(*b, [x0, y0, x1 - x0 + 1.0, y1 - y0 + 1.0]);
        }
    }
}

#[test]
fn yolo_seg_polygons_rasterise_back_to_the_masks() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let (_root, out) = scratch("yolo");
    let c = config(LabelFormat::YoloSeg, out.clone());
    let summary = collect(&library, &c, &mut |_| {}).unwrap();
    assert_eq!(summary.frames, FRAMES);
    assert!(summary.homes.iter().all(|&h| h < 38));
    let frames = expected(&library, &c);
    for (i, f) in frames.iter().enumerate() {
        let subset = if f.home >= 34 { "holdout" } else { "train" };
        assert!(out.join(format!("images/{subset}/{i:06}.png")).exists());
        let text =
            std::fs::read_to_string(out.join(format!("labels/{subset}/{i:06}.txt"))).unwrap();
        let (w, h) = (f.rgb.width as f32, f.rgb.height as f32);
        let labelled: Vec<_> = text
            .lines()
            .map(|line| {
                let v: Vec<f32> = line.split(' ').map(|t| t.parse().unwrap()).collect();
                let ring: Ring = v[1..].chunks(2).map(|p| [p[0] * w, p[1] * h]).collect();
                (v[0] as usize, vec![ring], None)
            })
            .collect();
        check(f, &labelled);
    }
    let yaml = std::fs::read_to_string(out.join("data.yaml")).unwrap();
    assert!(yaml.contains("val: images/holdout") && yaml.contains("  0: "));
}

#[test]
fn coco_polygons_and_boxes_match_the_masks() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let (_root, out) = scratch("coco");
    let c = config(LabelFormat::Coco, out.clone());
    collect(&library, &c, &mut |_| {}).unwrap();
    let frames = expected(&library, &c);
    let read = |subset: &str| -> serde_json::Value {
        let p = out.join(format!("annotations/instances_{subset}.json"));
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let docs = [read("train"), read("holdout")];
    assert_eq!(
        docs[0]["categories"].as_array().unwrap().len(),
        class_names().len()
    );
    for (i, f) in frames.iter().enumerate() {
        let doc = &docs[usize::from(f.home >= 34)];
        let labelled: Vec<_> = doc["annotations"]
            .as_array()
            .unwrap()
            .iter()
            .filter(|a| a["image_id"] == i)
            .map(|a| {
                let rings: Vec<Ring> = a["segmentation"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|poly| {
                        let v: Vec<f32> = poly
                            .as_array()
                            .unwrap()
                            .iter()
                            .map(|x| x.as_f64().unwrap() as f32)
                            .collect();
                        v.chunks(2).map(|p| [p[0], p[1]]).collect()
                    })
                    .collect();
                let b: Vec<f32> = a["bbox"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|x| x.as_f64().unwrap() as f32)
                    .collect();
                let class = a["category_id"].as_u64().unwrap() as usize - 1;
                (class, rings, Some([b[0], b[1], b[2], b[3]]))
            })
            .collect();
        check(f, &labelled);
    }
}

#[test]
fn bad_values_are_refused() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let (_root, out) = scratch("bad");
    let bad = CollectConfig {
        every: 0,
        ..config(LabelFormat::Coco, out.clone())
    };
    let e = collect(&library, &bad, &mut |_| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("every is 0"), "{e}");
    let rl = CollectConfig {
        agent: AgentKind::Rl,
        ..config(LabelFormat::Coco, out)
    };
    assert!(collect(&library, &rl, &mut |_| {}).is_err());
}

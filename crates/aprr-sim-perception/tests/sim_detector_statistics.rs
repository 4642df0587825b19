//! The simulated detector's statistics over many seeded samples of `train` homes: recall rises
//! with visible pixels, confidence with visible fraction, a better viewpoint raises confidence,
//! the transient false-positive rate matches its config, and the same seed gives the same
//! detections.

use aprr_perception::{Detections, Vocabulary};
use aprr_sim::{Env, HomeLibrary, SimConfig, train_episode};
use aprr_sim_perception::{
    Calibration, SimDetector, SimDetectorConfig, SimFrame, SimPerception, calibrate,
};
use aprr_types::Action;
use std::sync::{Arc, OnceLock};

fn library() -> &'static (Arc<HomeLibrary>, Vec<aprr_sim::Episode>) {
    static L: OnceLock<(Arc<HomeLibrary>, Vec<aprr_sim::Episode>)> = OnceLock::new();
    L.get_or_init(|| {
        let lib = Arc::new(HomeLibrary::new(SimConfig::default()));
        let eps = (0..120)
            .map(|k| train_episode(&lib, 0, k).unwrap())
            .collect();
        (lib, eps)
    })
}

fn curves(config: &SimDetectorConfig) -> Calibration {
    let (lib, eps) = library();
    calibrate(lib, eps, config, 400, 11).unwrap()
}

#[test]
fn recall_rises_with_pixels_and_confidence_with_visible_fraction() {
    let c = curves(&SimDetectorConfig::default());
    let few: Vec<_> = c
        .objects_by_pixels
        .iter()
        .filter(|b| b.upper <= 20.0 && b.count > 0)
        .collect();
    let many: Vec<_> = c
        .objects_by_pixels
        .iter()
        .filter(|b| b.upper > 80.0 && b.count > 0)
        .collect();
    assert!(!few.is_empty() && !many.is_empty(), "{c:?}");
    let recall = |bins: &[&aprr_sim_perception::Bin]| {
        bins.iter().map(|b| b.recall * b.count as f32).sum::<f32>()
            / bins.iter().map(|b| b.count as f32).sum::<f32>()
    };
    assert!(
        recall(&many) > recall(&few) + 0.3,
        "recall few px {} vs many px {}",
        recall(&few),
        recall(&many)
    );
    let f = &c.all_by_visible_fraction;
    let (low, high) = (&f[0], f.last().unwrap());
    assert!(low.count >= 10 && high.count >= 10, "{f:?}");
    assert!(
        high.mean_confidence > low.mean_confidence + 0.1,
        "confidence occluded {} vs visible {}",
        low.mean_confidence,
        high.mean_confidence
    );
}

#[test]
fn the_best_viewpoint_raises_confidence() {
    let c = curves(&SimDetectorConfig::default());
    assert!(
        c.best_viewpoint_confidence > c.far_confidence + 0.1,
        "best {} vs far {}",
        c.best_viewpoint_confidence,
        c.far_confidence
    );
    assert!(
        c.best_viewpoint_recall > c.far_recall,
        "best {} vs far {}",
        c.best_viewpoint_recall,
        c.far_recall
    );
}

#[test]
fn transient_false_positive_rate_matches_the_config() {
    // Look-alikes and background spots off: every false positive is transient, and at
    // threshold 0.5 their rate is the configured one.
    for rate in [0.0, 0.5] {
        let config = SimDetectorConfig {
            false_positives_per_frame: rate,
            confusion_rate: 0.0,
            background_spots_per_receptacle: 0.0,
            ..Default::default()
        };
        let c = curves(&config);
        let at_half = c.thresholds.iter().find(|r| r.threshold == 0.5).unwrap();
        assert!(
            (at_half.false_positives_per_frame - rate).abs() < 0.1,
            "configured {rate}, measured {}",
            at_half.false_positives_per_frame
        );
    }
}

#[test]
fn same_seed_same_detections() {
    let (lib, eps) = library();
    let run = |seed: u64| {
        let mut env = Env::new(lib.clone());
        let mut det = SimDetector::new(SimDetectorConfig::default(), seed).unwrap();
        let vocab = Vocabulary::for_goal(eps[5].goal);
        let mut all = Vec::new();
        env.reset(&eps[5]).unwrap();
        for k in 0..30 {
            let a = if k % 4 == 0 {
                Action::TurnLeft
            } else {
                Action::MoveForward
            };
            env.step(a).unwrap();
            let frame = SimFrame::of(&env).unwrap();
            let mut out = Detections::default();
            det.detect(&frame, &vocab, &mut out).unwrap();
            all.push(out);
        }
        all
    };
    assert_eq!(run(3), run(3));
}

#[test]
fn the_shipped_config_holds_the_defaults_and_bad_values_are_named() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
    assert_eq!(
        SimDetectorConfig::from_toml_file(&dir.join("sim_detector.toml")).unwrap(),
        SimDetectorConfig::default()
    );
    let bad = SimDetectorConfig {
        threshold: 1.5,
        ..Default::default()
    };
    let e = SimDetector::new(bad, 0).unwrap_err().to_string();
    assert!(e.contains("threshold") && e.contains("1.5"), "{e}");
}

//! The simulated detector fails the way real detectors fail (issue 16), measured on `train`
//! homes with seeded samples: look-alikes become false targets at their configured rate and
//! again from nearby views; false positives rise as the threshold falls; background spots fire
//! again when seen again; an instance's confidence error is correlated between nearby views and
//! not between far-apart ones.

use aprr_perception::{Category, Detections, Vocabulary};
use aprr_sim::{Home, HomeLibrary, SimConfig, train_episode};
use aprr_sim_perception::{
    PoseViewer, SimDetector, SimDetectorConfig, SimPerception, calibrate, look_alike,
};
use aprr_types::{Goal, InstanceId, Pose2, ReceptacleCategory, Split};
use std::sync::{Arc, OnceLock};

fn library() -> &'static Arc<HomeLibrary> {
    static L: OnceLock<Arc<HomeLibrary>> = OnceLock::new();
    L.get_or_init(|| Arc::new(HomeLibrary::new(SimConfig::default())))
}

/// Renders `pose` in `home` and runs `detector` on it; `out` is the last look's detections.
struct Looker {
    view: PoseViewer,
    out: Detections,
}

impl Looker {
    fn new() -> Self {
        Self {
            view: PoseViewer::new(),
            out: Detections::default(),
        }
    }

    fn look(&mut self, home: &Home, pose: Pose2, det: &mut SimDetector, vocab: &Vocabulary) {
        let camera = &library().config().camera;
        self.out = self
            .view
            .look(home, camera, pose, det, vocab)
            .unwrap()
            .clone();
    }
}

/// A detector with only look-alike errors (no false positives), threshold 0.
fn look_alike_only(rate: f32) -> SimDetector {
    let config = SimDetectorConfig {
        threshold: 0.0,
        confusion_rate: rate,
        false_positives_per_frame: 0.0,
        background_spots_per_receptacle: 0.0,
        ..Default::default()
    };
    SimDetector::new(config, 1).unwrap()
}

/// Per view of an object whose category has a look-alike, with the look-alike as the goal:
/// whether the object was taken for the goal, and the same one agent turn (15 deg) or 0.25 m
/// further.
fn look_alike_views(rate: f32) -> Vec<(bool, Option<bool>)> {
    let mut det = look_alike_only(rate);
    let mut looker = Looker::new();
    let mut out = Vec::new();
    for h in 0..38 {
        let home = library().get(Split::Train, h).unwrap();
        for (i, o) in home.objects.iter().enumerate() {
            let Some(Category::Object(other)) = look_alike(Category::Object(o.category)) else {
                continue;
            };
            let goal = Goal {
                object: other,
                start_receptacle: ReceptacleCategory::all().next().unwrap(),
                goal_receptacle: ReceptacleCategory::all().next().unwrap(),
            };
            let vocab = Vocabulary::for_goal(goal);
            for v in home.viewpoints[i].iter().step_by(3).take(4) {
                let pose = Pose2::new(v.position.x, v.position.y, v.yaw);
                let taken = |det: &SimDetector| {
                    det.sources()
                        .iter()
                        .find(|s| s.instance == o.id && s.visible_pixels >= 10.0)
                        .map(|s| s.reported && s.seen_as == vocab.categories[0])
                };
                looker.look(&home, pose, &mut det, &vocab);
                let Some(first) = taken(&det) else { continue };
                let next = Pose2::new(v.position.x, v.position.y, v.yaw + 15f32.to_radians());
                looker.look(&home, next, &mut det, &vocab);
                out.push((first, taken(&det)));
            }
        }
    }
    out
}

#[test]
fn look_alikes_are_reported_as_the_target_at_their_rate_and_again_from_nearby() {
    let views = look_alike_views(0.3);
    let n = views.len() as f32;
    assert!(n > 300.0, "{n} views");
    let rate = views.iter().filter(|v| v.0).count() as f32 / n;
    assert!(
        (rate - 0.3).abs() < 0.08,
        "configured 0.3, measured {rate} over {n} views"
    );
    // Fooled once, fooled again one turn later far more often than the base rate.
    let again: Vec<bool> = views.iter().filter(|v| v.0).filter_map(|v| v.1).collect();
    let repeat = again.iter().filter(|&&b| b).count() as f32 / again.len() as f32;
    assert!(
        repeat > 0.7,
        "repeat rate {repeat} over {} pairs",
        again.len()
    );
    assert!(
        look_alike_views(0.0)
            .iter()
            .all(|v| !v.0 && v.1 != Some(true))
    );
}

#[test]
fn a_confusable_look_alike_passes_the_default_threshold_from_a_good_view() {
    let config = SimDetectorConfig {
        confusion_rate: 1.0,
        false_positives_per_frame: 0.0,
        background_spots_per_receptacle: 0.0,
        ..Default::default()
    };
    let mut det = SimDetector::new(config, 2).unwrap();
    let mut looker = Looker::new();
    let (mut seen, mut reported) = (0, 0);
    for h in 0..10 {
        let home = library().get(Split::Train, h).unwrap();
        for (i, o) in home.objects.iter().enumerate() {
            let Some(Category::Object(other)) = look_alike(Category::Object(o.category)) else {
                continue;
            };
            let Some(v) = home.viewpoints[i]
                .iter()
                .max_by(|a, b| a.coverage.total_cmp(&b.coverage))
            else {
                continue;
            };
            let r = ReceptacleCategory::all().next().unwrap();
            let vocab = Vocabulary::for_goal(Goal {
                object: other,
                start_receptacle: r,
                goal_receptacle: r,
            });
            looker.look(
                &home,
                Pose2::new(v.position.x, v.position.y, v.yaw),
                &mut det,
                &vocab,
            );
            seen += 1;
            reported += usize::from(
                looker
                    .out
                    .items
                    .iter()
                    .any(|d| d.category == vocab.categories[0]),
            );
        }
    }
    assert!(seen > 30 && reported * 2 > seen, "{reported} of {seen}");
}

#[test]
fn false_positives_rise_as_the_threshold_falls() {
    let lib = library();
    let episodes: Vec<_> = (0..80).map(|k| train_episode(lib, 0, k).unwrap()).collect();
    let c = calibrate(lib, &episodes, &SimDetectorConfig::default(), 300, 5).unwrap();
    for w in c.thresholds.windows(2) {
        let (lo, hi) = (&w[0], &w[1]);
        assert!(
            lo.false_positives_per_frame > hi.false_positives_per_frame
                || hi.false_positives_per_frame == 0.0,
            "{} at {} vs {} at {}",
            lo.false_positives_per_frame,
            lo.threshold,
            hi.false_positives_per_frame,
            hi.threshold
        );
        assert!(lo.false_targets_per_frame >= hi.false_targets_per_frame);
        assert!(lo.recall >= hi.recall);
    }
    let at = |t: f32| {
        c.thresholds
            .iter()
            .find(|r| (r.threshold - t).abs() < 1e-6)
            .unwrap()
    };
    assert!(at(0.3).false_targets_per_frame > 2.0 * at(0.5).false_targets_per_frame);
    assert!(
        at(0.3).background_false_targets_per_frame > at(0.5).background_false_targets_per_frame
    );
}

#[test]
fn background_spots_fire_again_when_seen_again() {
    let config = SimDetectorConfig {
        threshold: 0.3,
        false_positives_per_frame: 0.0,
        confusion_rate: 0.0,
        background_spots_per_receptacle: 2.0,
        ..Default::default()
    };
    let mut det = SimDetector::new(config, 3).unwrap();
    let mut looker = Looker::new();
    let (mut fired, mut again) = (0, 0);
    for k in 0..120u64 {
        let e = train_episode(library(), 1, k).unwrap();
        let home = library().get(Split::Train, e.home.0).unwrap();
        let vocab = Vocabulary::for_goal(e.goal);
        for turn in 0..8 {
            let pose = Pose2::new(
                e.start.x,
                e.start.y,
                turn as f32 * std::f32::consts::FRAC_PI_4,
            );
            det.reset(k * 8 + turn);
            looker.look(&home, pose, &mut det, &vocab);
            let spots: Vec<usize> = det
                .false_positives()
                .iter()
                .filter_map(|f| f.spot)
                .collect();
            if spots.is_empty() {
                continue;
            }
            // The same view in another episode (another per-frame stream).
            det.reset(1_000_000 + k * 8 + turn);
            looker.look(&home, pose, &mut det, &vocab);
            let now: Vec<usize> = det
                .false_positives()
                .iter()
                .filter_map(|f| f.spot)
                .collect();
            fired += spots.len();
            again += spots.iter().filter(|s| now.contains(s)).count();
        }
    }
    assert!(fired >= 20, "{fired} spots fired");
    assert!(
        again as f32 > 0.75 * fired as f32,
        "{again} of {fired} fired again"
    );
}

#[test]
fn the_confidence_error_is_correlated_between_nearby_views_only() {
    let lib = library();
    let episodes: Vec<_> = (0..80).map(|k| train_episode(lib, 0, k).unwrap()).collect();
    let c = calibrate(lib, &episodes, &SimDetectorConfig::default(), 300, 9).unwrap();
    let k = c.correlation;
    assert!(k.nearby_pairs >= 100 && k.far_pairs >= 20, "{k:?}");
    assert!(k.nearby_error > 0.6, "{k:?}");
    assert!(
        k.far_error < 0.35 && k.nearby_error > k.far_error + 0.4,
        "{k:?}"
    );
    // Independent per-frame noise only: no correlation one step apart either.
    let frame_only = SimDetectorConfig {
        view_noise: 0.0,
        frame_noise: 0.12,
        ..Default::default()
    };
    let c = calibrate(lib, &episodes, &frame_only, 300, 9).unwrap();
    assert!(
        c.correlation.nearby_error.abs() < 0.25,
        "{:?}",
        c.correlation
    );
}

#[test]
fn persistent_errors_are_the_same_in_every_episode_of_a_home() {
    let home = library().get(Split::Train, 4).unwrap();
    let e = (0..200u64)
        .map(|k| train_episode(library(), 0, k).unwrap())
        .find(|e| e.home.0 == 4)
        .unwrap();
    let vocab = Vocabulary::for_goal(e.goal);
    let mut looker = Looker::new();
    let mut errors = |seed: u64| {
        let config = SimDetectorConfig {
            frame_noise: 0.0,
            ..Default::default()
        };
        let mut det = SimDetector::new(config, seed).unwrap();
        looker.look(&home, e.start, &mut det, &vocab);
        let mut v: Vec<(InstanceId, f32)> = det
            .sources()
            .iter()
            .map(|s| (s.instance, s.error))
            .collect();
        v.sort_by_key(|x| x.0);
        (v, det.background_spots().to_vec())
    };
    let a = errors(1);
    let b = errors(2);
    assert!(!a.0.is_empty());
    assert_eq!(a, b);
}

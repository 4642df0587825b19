//! Evaluations that differ only in their last mile can share one exploration
//! (`evaluate_shared`, which `aprr reproduce` uses): each run directory gets the episodes that the
//! evaluation alone gives (wall times aside), with the simulated detector's random stream copied
//! at each branch, with a hand-over at the STOP and one on a confirmed target (the exploration
//! goes on after that branch leaves), and when one of the directories is resumed.

mod common;

use aprr_agent::{AgentKind, HandOver, LastMileKind};
use aprr_eval::{EpisodeResult, EvalConfig, evaluate, evaluate_shared, read_results};
use aprr_perception::PerceptionMode;
use aprr_sim::{HomeLibrary, SimConfig, val_episodes};
use std::path::{Path, PathBuf};

fn shipped_last_mile() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/last_mile.safetensors")
}

/// Rule* with the simulated detector: no last mile, the greedy one, the learned one at the STOP
/// and the learned one on a target confirmed within 2 m, each into `root/<k>`.
fn configs(root: &Path) -> Vec<EvalConfig> {
    let base = |k: usize| {
        common::eval_config(
            root.join(k.to_string()),
            AgentKind::Rule,
            PerceptionMode::SimDetector,
            2,
            800,
        )
    };
    let mut greedy = base(1);
    greedy.last_mile = LastMileKind::GreedyConfidence;
    let mut learned = base(2);
    learned.last_mile = LastMileKind::Learned;
    learned.last_mile_checkpoint = shipped_last_mile();
    learned.last_mile_actions = "greedy-stop-head:0.5".parse().unwrap();
    let mut confirmed = learned.clone();
    confirmed.out = root.join("3");
    confirmed.last_mile_config.hand_over = HandOver::Confirmed;
    vec![base(0), greedy, learned, confirmed]
}

fn results(out: &Path) -> Vec<EpisodeResult> {
    let mut r = read_results(&out.join("episodes.jsonl")).unwrap();
    r.sort_by_key(|e| e.episode);
    r.iter().map(EpisodeResult::without_time).collect()
}

#[test]
fn a_shared_exploration_gives_each_run_its_own_episodes() {
    let root_scratch = tempfile::tempdir().unwrap();
    let root = root_scratch.path().join("aprr-shared");
    let library = HomeLibrary::new(SimConfig::default());
    let episodes = &val_episodes(&library).unwrap()[..3];
    let alone = configs(&root.join("alone"));
    for c in &alone {
        evaluate(c, "val", episodes).unwrap();
    }
    // One directory already holds its first episode: the pass resumes it.
    let shared = configs(&root.join("shared"));
    evaluate(&shared[2], "val", &episodes[..1]).unwrap();
    let summaries = evaluate_shared(&shared, "val", episodes).unwrap();
    assert_eq!(summaries.len(), 4);
    for (a, s) in alone.iter().zip(&shared) {
        let (expected, got) = (results(&a.out), results(&s.out));
        assert_eq!(got.len(), 3);
        assert_eq!(got, expected, "{}", s.out.display());
    }
    // The last miles took over somewhere, and the confirmed hand-over came before a STOP.
    let stops = |k: usize| {
        results(&shared[k].out)
            .iter()
            .filter(|r| r.exploration_stop.is_some())
            .count()
    };
    assert!(stops(2) > 0 && stops(3) > 0);
    let confirmed = results(&shared[3].out);
    assert!(
        confirmed
            .iter()
            .filter_map(|r| r.exploration_stop)
            .any(|s| s.confirmed),
        "{confirmed:?}"
    );
}

#[test]
fn evaluations_that_explore_differently_are_refused() {
    let root_scratch = tempfile::tempdir().unwrap();
    let root = root_scratch.path().join("aprr-shared-bad");
    let mut c = configs(&root);
    c[1].perception = aprr_eval::PerceptionConfig::of_mode(PerceptionMode::Gt);
    let library = HomeLibrary::new(SimConfig::default());
    let episodes = &val_episodes(&library).unwrap()[..1];
    let e = evaluate_shared(&c, "val", episodes)
        .unwrap_err()
        .to_string();
    assert!(e.contains("do not share their exploration"), "{e}");
    let mut same_dir = configs(&root);
    same_dir[1].out = same_dir[0].out.clone();
    let e = evaluate_shared(&same_dir, "val", episodes)
        .unwrap_err()
        .to_string();
    assert!(e.contains("one directory"), "{e}");
    assert!(
        !root.exists(),
        "nothing is written before the configs are checked"
    );
}

//! The evaluator: an interrupted run resumed on the same directory gives the same summary as an
//! uninterrupted one, and 1 and 2 threads give identical episode logs apart from wall times.

mod common;

use aprr_agent::AgentKind;
use aprr_eval::{EvalConfig, evaluate, read_results};
use aprr_perception::PerceptionMode;
use aprr_sim::{HomeLibrary, SimConfig, val_episodes};
use std::path::PathBuf;

fn config(out: PathBuf, threads: usize, mode: PerceptionMode) -> EvalConfig {
    common::eval_config(out, AgentKind::Rule, mode, threads, 120)
}

fn episodes() -> Vec<aprr_sim::Episode> {
    let lib = HomeLibrary::new(SimConfig::default());
    let all = val_episodes(&lib).unwrap();
    // Six episodes from different homes.
    all.iter().step_by(67).copied().take(6).collect()
}

#[test]
fn resumed_runs_match_uninterrupted_runs() {
    let eps = episodes();
    let (_whole_scratch, whole) = common::scratch("whole");
    let s_whole = evaluate(
        &config(whole.clone(), 2, PerceptionMode::SimDetector),
        "val",
        &eps,
    )
    .unwrap();
    let (_parts_scratch, parts) = common::scratch("parts");
    // "Interrupted" after three episodes, with a half-written fourth line.
    evaluate(
        &config(parts.clone(), 2, PerceptionMode::SimDetector),
        "val",
        &eps[..3],
    )
    .unwrap();
    let log = parts.join("episodes.jsonl");
    let mut text = std::fs::read_to_string(&log).unwrap();
    text.push_str("{\"episode\": 99, \"hom");
    std::fs::write(&log, text).unwrap();
    let s_parts = evaluate(
        &config(parts.clone(), 1, PerceptionMode::SimDetector),
        "val",
        &eps,
    )
    .unwrap();
    let strip = |mut s: aprr_eval::Summary| {
        s.wall_s = 0.0;
        s.episode_wall_s = 0.0;
        s
    };
    assert_eq!(strip(s_whole), strip(s_parts));
    let a: Vec<_> = read_results(&whole.join("episodes.jsonl"))
        .unwrap()
        .iter()
        .map(|r| r.without_time())
        .collect();
    let b: Vec<_> = read_results(&log)
        .unwrap()
        .iter()
        .map(|r| r.without_time())
        .collect();
    assert_eq!(a, b);
    assert!(whole.join("summary.json").is_file() && whole.join("report.md").is_file());
}

#[test]
fn one_and_two_threads_give_identical_logs() {
    let eps = episodes();
    let ((_one_scratch, one), (_two_scratch, two)) =
        (common::scratch("one"), common::scratch("two"));
    evaluate(&config(one.clone(), 1, PerceptionMode::Gt), "val", &eps).unwrap();
    evaluate(&config(two.clone(), 2, PerceptionMode::Gt), "val", &eps).unwrap();
    let a: Vec<_> = read_results(&one.join("episodes.jsonl"))
        .unwrap()
        .iter()
        .map(|r| r.without_time())
        .collect();
    let b: Vec<_> = read_results(&two.join("episodes.jsonl"))
        .unwrap()
        .iter()
        .map(|r| r.without_time())
        .collect();
    assert_eq!(a.len(), 6);
    assert_eq!(a, b);
    assert!(
        a.windows(2).all(|w| w[0].episode < w[1].episode),
        "in episode order"
    );
}

//! Without a last mile the evaluator gives the episodes it gave before the last mile existed:
//! Rule* with ground truth on the first 4 val episodes equals the committed lines of the full
//! val run (`aprr eval --agent rule --split val`, wall times zeroed; its 400 episodes give the
//! published 57.75% SR).

mod common;

use aprr_agent::AgentKind;
use aprr_eval::{EpisodeResult, evaluate, read_results};
use aprr_perception::PerceptionMode;
use aprr_sim::{HomeLibrary, SimConfig, val_episodes};

#[test]
fn rule_star_episodes_are_those_of_the_published_run() {
    let golden = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/rule_gt_val_first4.jsonl");
    let expected: Vec<EpisodeResult> = read_results(&golden).unwrap();
    let out_scratch = tempfile::tempdir().unwrap();
    let out = out_scratch.path().join("aprr-no-lm");
    let config = common::eval_config(out.clone(), AgentKind::Rule, PerceptionMode::Gt, 2, 800);
    let library = HomeLibrary::new(SimConfig::default());
    let episodes = &val_episodes(&library).unwrap()[..4];
    evaluate(&config, "val", episodes).unwrap();
    let mut got = read_results(&out.join("episodes.jsonl")).unwrap();
    got.sort_by_key(|r| r.episode);
    let got: Vec<_> = got.iter().map(EpisodeResult::without_time).collect();
    assert_eq!(got, expected);
}

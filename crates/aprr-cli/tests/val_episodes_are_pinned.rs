//! The benchmark's val episodes do not change by accident: `aprr episodes --split val --json`
//! equals the statistics recorded in `tests/data/val_episode_statistics.json` (written by the
//! binary of f3a4060, before materials and the detector's version 2, which must leave homes and
//! episodes as they were). A change that is meant to alter the benchmark regenerates the file
//! and says why (TASK.md section 3).

mod common;

use common::aprr;

#[test]
fn val_episode_statistics_are_the_recorded_ones() {
    let (ok, text) = aprr(&["episodes", "--split", "val", "--json"]);
    assert!(ok, "{text}");
    let line = text
        .lines()
        .find(|l| l.starts_with('{'))
        .expect("a JSON line");
    let now: serde_json::Value = serde_json::from_str(line).unwrap();
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/val_episode_statistics.json"
    );
    let recorded: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(now, recorded);
}

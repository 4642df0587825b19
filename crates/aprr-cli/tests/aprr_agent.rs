//! `aprr eval --agent aprr`: with lambda fixed at 0 and A_final's argmax it is Rule*, episode for
//! episode (the mixture's record aside); a learned lambda needs a Decision Net; bad values are
//! refused.

mod common;
use common::aprr;
use std::path::Path;

/// The episode lines of a run directory without their wall times, and their mixture records.
fn episode_lines(dir: &Path) -> (Vec<serde_json::Value>, Vec<serde_json::Value>) {
    let text = std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap();
    let mut mixtures = Vec::new();
    let lines = text
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            let o = v.as_object_mut().unwrap();
            o.remove("wall_s");
            mixtures.extend(o.remove("mixture"));
            v
        })
        .collect();
    (lines, mixtures)
}

fn shipped(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
        .display()
        .to_string()
}

#[test]
fn lambda_zero_is_rule_star_episode_for_episode() {
    let common = ["--split", "train", "--episodes", "3", "--max-steps", "300"];
    let (_rule_scratch, rule) = common::scratch("rule");
    let (ok, text) = aprr(
        &[
            &["eval", "--agent", "rule", "--out", rule.to_str().unwrap()],
            &common[..],
        ]
        .concat(),
    );
    assert!(ok, "{text}");
    let (_mixed_scratch, mixed) = common::scratch("lambda0");
    let checkpoint = shipped("models/rl_star.safetensors");
    let args = [
        "eval",
        "--agent",
        "aprr",
        "--lambda",
        "fixed:0",
        "--checkpoint",
        &checkpoint,
        "--out",
        mixed.to_str().unwrap(),
    ];
    let (ok, text) = aprr(&[&args[..], &common[..]].concat());
    assert!(ok, "{text}");
    let (rule_lines, none) = episode_lines(&rule);
    let (mixed_lines, mixtures) = episode_lines(&mixed);
    assert!(none.is_empty(), "Rule* records no mixture");
    assert_eq!(rule_lines.len(), 3);
    assert_eq!(mixed_lines, rule_lines);
    for m in mixtures {
        assert_eq!(m["mean_lambda"], 0.0);
        assert_eq!(m["overrule_share"], 0.0);
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(mixed.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["lambda"], "fixed:0");
    assert_eq!(run["agent"], "aprr");
}

#[test]
fn a_learned_lambda_needs_a_decision_net_and_bad_lambdas_are_refused() {
    let (_out_scratch, out) = common::scratch("refused");
    let checkpoint = shipped("models/rl_star.safetensors");
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "aprr",
        "--checkpoint",
        &checkpoint,
        "--episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && text.contains("without a Decision Net"), "{text}");
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "aprr",
        "--lambda",
        "fixed:2",
        "--checkpoint",
        &checkpoint,
        "--episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && text.contains("`fixed:X` with X in [0, 1]"), "{text}");
}

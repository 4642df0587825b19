//! Replicates of a sampling agent: `aprr eval --action-seed S` keeps seed 0's episodes as they
//! were and gives other episodes for another seed; a run directory holds one seed (a resume
//! with another is refused by name); an agent that draws nothing at random refuses a seed; and
//! `aprr compare BASE R1 R2` averages replicates per episode, refusing runs that are not
//! replicates of one agent.

mod common;
use common::aprr;
use std::path::Path;

/// The episode lines of a run directory without their wall times.
fn episodes(dir: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap();
    text.lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("wall_s");
            v
        })
        .collect()
}

/// RL* with sampled moves on 3 short train episodes, into `dir`, with `extra` flags.
fn rl(dir: &Path, extra: &[&str]) -> (bool, String) {
    let args = [
        &[
            "eval",
            "--agent",
            "rl",
            "--rl-actions",
            "sample",
            "--split",
            "train",
            "--episodes",
            "3",
            "--max-steps",
            "60",
            "--threads",
            "1",
            "--out",
            dir.to_str().unwrap(),
        ][..],
        extra,
    ]
    .concat();
    aprr(&args)
}

#[test]
fn action_seeds_give_replicates_and_compare_averages_them() {
    let scratch = tempfile::tempdir().unwrap();
    let [plain, zero, one, two] = ["plain", "zero", "one", "two"].map(|n| scratch.path().join(n));
    for (dir, extra) in [
        (&plain, &[][..]),
        (&zero, &["--action-seed", "0"][..]),
        (&one, &["--action-seed", "1"][..]),
        (&two, &["--action-seed", "2"][..]),
    ] {
        let (ok, text) = rl(dir, extra);
        assert!(ok, "{text}");
    }
    assert_eq!(
        episodes(&plain),
        episodes(&zero),
        "seed 0 is today's stream"
    );
    assert_ne!(episodes(&zero), episodes(&one), "another seed, other moves");
    assert_ne!(episodes(&one), episodes(&two));

    // One seed per run directory.
    let (ok, text) = rl(&one, &["--action-seed", "2"]);
    assert!(!ok && text.contains("action_seed"), "{text}");
    let (ok, text) = rl(&zero, &["--action-seed", "1"]);
    assert!(!ok && text.contains("action_seed"), "{text}");

    let (_base_scratch, base) = common::scratch("base");
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--split",
        "train",
        "--episodes",
        "3",
        "--max-steps",
        "60",
        "--threads",
        "1",
        "--out",
        base.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let (b, r0, r1, r2) = (
        base.to_str().unwrap(),
        zero.to_str().unwrap(),
        one.to_str().unwrap(),
        two.to_str().unwrap(),
    );
    let plot = base.join("replicates.png");
    let (ok, text) = aprr(&[
        "compare",
        b,
        r0,
        r1,
        r2,
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert!(std::fs::metadata(&plot).unwrap().len() > 1000, "a picture");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let steps = |d: &Path| -> Vec<f64> {
        episodes(d)
            .iter()
            .map(|e| e["steps"].as_f64().unwrap())
            .collect()
    };
    let mean: f64 = [&zero, &one, &two]
        .iter()
        .flat_map(|d| steps(d))
        .sum::<f64>()
        / 9.0;
    let got = v["metrics"]["steps"]["b"].as_f64().unwrap();
    assert!((got - mean).abs() < 1e-9, "{got} vs {mean}");
    assert_eq!(v["replicates"]["replicates"], 3);
    assert_eq!(v["mcnemar"].as_array().map(Vec::len), Some(3));

    // Not replicates: the same seed twice, or another agent.
    let (ok, text) = aprr(&["compare", b, r1, r1]);
    assert!(!ok && text.contains("same action seed"), "{text}");
    let (ok, text) = aprr(&["compare", b, r1, b]);
    assert!(!ok && text.contains("is not a replicate"), "{text}");
}

#[test]
fn an_agent_that_draws_nothing_refuses_an_action_seed() {
    for extra in [
        &["--agent", "rule"][..],
        &["--agent", "rl", "--rl-actions", "greedy"][..],
    ] {
        let (_out_scratch, out) = common::scratch("refused");
        let args = [
            &[
                "eval",
                "--split",
                "train",
                "--episodes",
                "1",
                "--max-steps",
                "20",
                "--action-seed",
                "5",
                "--out",
                out.to_str().unwrap(),
            ][..],
            extra,
        ]
        .concat();
        let (ok, text) = aprr(&args);
        assert!(!ok && text.contains("--action-seed 5"), "{text}");
    }
}

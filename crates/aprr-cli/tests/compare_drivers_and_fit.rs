//! `aprr compare-drivers` and `aprr fit-decision` end to end: the files they document, a
//! redraw beside another comparison, and bad values refused by name.

mod common;

use common::aprr;

#[test]
fn compare_drivers_writes_its_files_redraws_and_feeds_the_fit() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-drivers");
    let (runs, fit) = (dir.join("drivers"), dir.join("fit"));
    let runs_s = runs.to_str().unwrap();
    let (ok, text) = aprr(&[
        "compare-drivers",
        "--episodes",
        "2",
        "--every",
        "100",
        "--hold",
        "8",
        "--threads",
        "1",
        "--out",
        runs_s,
    ]);
    assert!(ok, "{text}");
    for f in [
        "branch_points.jsonl",
        "summary.md",
        "comparison.json",
        "branch_points.png",
    ] {
        assert!(runs.join(f).is_file(), "{f}: {text}");
    }
    let lines = std::fs::read_to_string(runs.join("branch_points.jsonl")).unwrap();
    assert!(lines.lines().count() >= 1, "{text}");
    let png = runs.join("branch_points.png");
    std::fs::remove_file(&png).unwrap();
    let (ok, text) = aprr(&[
        "compare-drivers",
        "--redraw",
        "--out",
        runs_s,
        "--beside",
        runs_s,
    ]);
    assert!(ok && png.is_file(), "{text}");
    let (ok, text) = aprr(&[
        "fit-decision",
        "--branches",
        runs_s,
        "--hold",
        "8",
        "--epochs",
        "1",
        "--folds",
        "0",
        "--out",
        fit.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    assert!(fit.join("model.safetensors").is_file() && fit.join("fit.json").is_file());
    // The fitted checkpoint is an APRR agent's, with the comparison's stretch.
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "aprr",
        "--checkpoint",
        fit.join("model.safetensors").to_str().unwrap(),
        "--split",
        "train",
        "--episodes",
        "1",
        "--max-steps",
        "20",
        "--out",
        dir.join("eval").to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
}

#[test]
fn bad_values_are_refused_by_name() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-drivers-bad");
    let out = dir.to_str().unwrap();
    let (ok, text) = aprr(&["compare-drivers", "--every", "0", "--out", out]);
    assert!(!ok && text.contains("every = 0"), "{text}");
    let (ok, text) = aprr(&["compare-drivers", "--driver", "coin", "--out", out]);
    assert!(!ok && text.contains("unknown stretch driver"), "{text}");
    let (ok, text) = aprr(&[
        "fit-decision",
        "--branches",
        out,
        "--hold",
        "0",
        "--out",
        out,
    ]);
    assert!(!ok && text.contains("--hold 0"), "{text}");
    for (flag, value, message) in [
        ("--lr", "0", "--lr 0 is out of range"),
        ("--tie-weight", "1.5", "--tie-weight 1.5 is out of range"),
        ("--folds", "1", "--folds 1 leaves nothing"),
    ] {
        let args = [
            "fit-decision",
            "--branches",
            out,
            "--hold",
            "8",
            flag,
            value,
            "--out",
            out,
        ];
        let (ok, text) = aprr(&args);
        assert!(!ok && text.contains(message), "{flag}: {text}");
    }
    let (ok, text) = aprr(&[
        "fit-decision",
        "--branches",
        out,
        "--hold",
        "8",
        "--out",
        out,
    ]);
    assert!(!ok && text.contains("no such file"), "{text}");
}

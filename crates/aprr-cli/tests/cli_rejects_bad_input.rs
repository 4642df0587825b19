//! The CLI answers bad input with a clear message and a non-zero exit, never a panic.

mod common;

use common::aprr;

#[test]
fn unknown_split() {
    let (ok, text) = aprr(&["episodes", "--split", "validation"]);
    assert!(
        !ok && text.contains("invalid value 'validation' for '--split")
            && text.contains("[possible values: train, val]"),
        "{text}"
    );
}

#[test]
fn home_out_of_range() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-render");
    let (ok, text) = aprr(&[
        "render",
        "--split",
        "val",
        "--home",
        "12",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!ok && text.contains("home 12 is out of range"), "{text}");
}

#[test]
fn bad_resolutions() {
    for r in ["0x0", "100000x100000", "160"] {
        let (ok, text) = aprr(&["bench", "sim", "--resolution", r, "--steps", "10"]);
        assert!(!ok && text.contains("HEIGHTxWIDTH"), "{r}: {text}");
    }
}

#[test]
fn missing_config_file() {
    let (ok, text) = aprr(&["episodes", "--config", "/no/such.toml"]);
    assert!(!ok && text.contains("/no/such.toml"), "{text}");
}

#[test]
fn episodes_json_has_the_documented_keys() {
    let (ok, text) = aprr(&["episodes", "--split", "val", "--json"]);
    assert!(ok, "{text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON object");
    for key in [
        "homes",
        "episodes",
        "median_start_geodesic_m",
        "mean_area_m2",
    ] {
        assert!(v.get(key).is_some(), "missing {key}: {text}");
    }
    assert_eq!(v["homes"], 12);
    assert_eq!(v["episodes"], 400);
}

#[test]
fn bench_sim_json_shape() {
    let (ok, text) = aprr(&[
        "bench",
        "sim",
        "--resolution",
        "160x120",
        "--steps",
        "50",
        "--json",
    ]);
    assert!(ok, "{text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON object");
    assert!(v["steps_per_s"].as_f64().unwrap() > 0.0);
    assert_eq!(v["resolution"], "160x120");
    assert_eq!(v["threads"], 1);
    assert_eq!(v["envs_per_thread"], 1);
}

#[test]
fn bench_sim_steps_several_environments_per_thread_and_refuses_none() {
    let args = [
        "bench",
        "sim",
        "--steps",
        "30",
        "--episode-steps",
        "10",
        "--json",
    ];
    let (ok, text) = aprr(&[&args[..], &["--envs-per-thread", "3"]].concat());
    assert!(ok, "{text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON object");
    assert_eq!(v["envs_per_thread"], 3);
    // 30 steps over 3 environments: 10 each, within one episode each (one environment would
    // have started 2 episodes of 20 steps).
    assert_eq!(v["resets"], 3);
    let (ok, text) = aprr(&[&args[..], &["--envs-per-thread", "0"]].concat());
    assert!(
        !ok && text.contains("--envs-per-thread must be in 1..=64, got 0"),
        "{text}"
    );
}

#[test]
fn eval_rejects_unknown_agents_perceptions_zero_episodes_and_unwritable_outputs() {
    let out_scratch = tempfile::tempdir().unwrap();
    let out = out_scratch.path().join("aprr-cli-eval");
    let o = out.to_str().unwrap();
    let (ok, text) = aprr(&["eval", "--agent", "magic", "--out", o]);
    assert!(
        !ok && text.contains("invalid value 'magic' for '--agent")
            && text.contains("[possible values: fbe, polo, rule, rl, aprr]"),
        "{text}"
    );
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--perception",
        "x-ray",
        "--out",
        o,
    ]);
    assert!(
        !ok && text.contains("invalid value 'x-ray' for '--perception")
            && text.contains("[possible values: gt, sim-detector, onnx]"),
        "{text}"
    );
    let (ok, text) = aprr(&["eval", "--agent", "rule", "--episodes", "0", "--out", o]);
    assert!(
        !ok && text.contains("--episodes must be at least 1"),
        "{text}"
    );
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--out",
        "/proc/aprr-cannot-write-here",
    ]);
    assert!(
        !ok && text.contains("/proc/aprr-cannot-write-here"),
        "{text}"
    );
    let (ok, text) = aprr(&["table", "--runs", "/no/such/run"]);
    assert!(!ok && text.contains("/no/such/run/summary.json"), "{text}");
}

#[test]
fn eval_writes_the_documented_files_and_table_reads_them() {
    let out_scratch = tempfile::tempdir().unwrap();
    let out = out_scratch.path().join("aprr-cli-eval-ok");
    let o = out.to_str().unwrap();
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "fbe",
        "--perception",
        "gt",
        "--episodes",
        "2",
        "--max-steps",
        "60",
        "--threads",
        "1",
        "--viz",
        "1",
        "--out",
        o,
    ]);
    assert!(ok, "{text}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "agent",
        "perception",
        "episodes",
        "sr",
        "dtg",
        "dtg_geo",
        "pic",
        "spl",
        "mean_steps",
        "wall_s",
    ] {
        assert!(summary.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(summary["episodes"], 2);
    let lines = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 2);
    for key in [
        "episode",
        "success",
        "oriented_success",
        "dtg",
        "dtg_geo",
        "pic",
        "spl",
        "steps",
        "collisions",
        "wall_s",
        "end_reason",
    ] {
        assert!(
            lines
                .lines()
                .next()
                .unwrap()
                .contains(&format!("\"{key}\"")),
            "episode line lacks {key}"
        );
    }
    assert!(out.join("report.md").is_file());
    assert!(
        out.join("viz/episode_0000_topdown.png").is_file()
            && out.join("viz/episode_0000_frames.png").is_file()
    );
    let (ok, table) = aprr(&["table", "--runs", o, o]);
    assert!(ok && table.matches("| FBE | gt |").count() == 2, "{table}");
}

#[test]
fn missing_rl_checkpoint() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-rl");
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rl",
        "--checkpoint",
        "/no/model.safetensors",
        "--split",
        "val",
        "--episodes",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        !ok && text.contains("/no/model.safetensors") && text.contains("--checkpoint"),
        "{text}"
    );
}

#[test]
fn unknown_rl_action_selection() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-rl-sel");
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rl",
        "--rl-actions",
        "argmax",
        "--episodes",
        "1",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        !ok && text.contains("argmax") && text.contains("stop-when-likely"),
        "{text}"
    );
}

#[test]
fn collect_refuses_val_homes_and_bad_values() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-collect");
    let out = dir.to_str().unwrap();
    let (ok, text) = aprr(&["collect", "--split", "val", "--frames", "2", "--out", out]);
    assert!(!ok && text.contains("train homes only"), "{text}");
    let (ok, text) = aprr(&["collect", "--every", "0", "--frames", "2", "--out", out]);
    assert!(!ok && text.contains("every is 0"), "{text}");
    let (ok, text) = aprr(&["collect", "--format", "voc", "--out", out]);
    assert!(
        !ok && text.contains("[possible values: yolo-seg, coco]"),
        "{text}"
    );
    assert!(!dir.join("images").exists());
}

#[test]
fn calibrate_detector_json_lists_thresholds_and_draws_the_plot() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-calib");
    std::fs::create_dir_all(&dir).unwrap();
    let plot = dir.join("calibration.png");
    let (ok, text) = aprr(&[
        "calibrate-detector",
        "--frames",
        "20",
        "--json",
        "--plot",
        plot.to_str().unwrap(),
    ]);
    assert!(ok, "{text}");
    let line = text.lines().find(|l| l.starts_with('{')).unwrap();
    let c: serde_json::Value = serde_json::from_str(line).unwrap();
    let rows = c["thresholds"].as_array().unwrap();
    assert_eq!(rows.len(), 9);
    for (k, row) in rows.iter().enumerate() {
        let t = row["threshold"].as_f64().unwrap();
        assert!((t - 0.1 * (k + 1) as f64).abs() < 1e-6, "{row}");
        for key in ["precision", "recall", "false_positives_per_frame"] {
            assert!(row[key].is_number(), "{key}: {row}");
        }
    }
    assert!(std::fs::metadata(&plot).unwrap().len() > 10_000);
}

#[test]
fn last_mile_values_are_checked() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr-cli-lm");
    let out = dir.to_str().unwrap();
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--episodes",
        "1",
        "--last-mile",
        "learned",
        "--last-mile-checkpoint",
        "/no/such/last_mile.safetensors",
        "--out",
        out,
    ]);
    assert!(
        !ok && text.contains("/no/such/last_mile.safetensors: no such last-mile checkpoint"),
        "{text}"
    );
    std::fs::create_dir_all(&dir).unwrap();
    let junk = dir.join("junk.safetensors");
    std::fs::write(&junk, b"not a checkpoint").unwrap();
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--episodes",
        "1",
        "--last-mile",
        "learned",
        "--last-mile-checkpoint",
        junk.to_str().unwrap(),
        "--out",
        out,
    ]);
    assert!(!ok && text.contains("junk.safetensors"), "{text}");
    for (flag, value, expected) in [
        ("--last-mile-confirm-m", "0", "last_mile.confirm_distance_m"),
        ("--last-mile-actions", "maybe", "unknown action selection"),
        (
            "--last-mile-hand-over",
            "later",
            "[possible values: stop, confirmed]",
        ),
    ] {
        let (ok, text) = aprr(&[
            "eval",
            "--agent",
            "rule",
            "--episodes",
            "1",
            "--last-mile",
            "learned",
            flag,
            value,
            "--out",
            out,
        ]);
        assert!(!ok && text.contains(expected), "{flag} {value}: {text}");
    }
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--episodes",
        "1",
        "--last-mile",
        "greedy-confidence",
        "--last-mile-turn-deg",
        "0",
        "--out",
        out,
    ]);
    assert!(!ok && text.contains("last_mile.turn_deg"), "{text}");
    let (ok, text) = aprr(&["eval", "--last-mile", "magic", "--out", out]);
    assert!(
        !ok && text.contains("[possible values: none, learned, greedy-confidence]"),
        "{text}"
    );
}

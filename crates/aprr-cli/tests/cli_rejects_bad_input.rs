//! The CLI answers bad input with a clear message and a non-zero exit, never a panic.

use std::process::Command;

fn aprr(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_aprr"))
        .args(args)
        .output()
        .expect("run aprr");
    let text =
        String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("panicked"), "aprr {args:?} panicked: {text}");
    (out.status.success(), text)
}

#[test]
fn unknown_split() {
    let (ok, text) = aprr(&["episodes", "--split", "validation"]);
    assert!(!ok && text.contains("unknown split `validation`"), "{text}");
}

#[test]
fn home_out_of_range() {
    let dir = std::env::temp_dir().join(format!("aprr-cli-render-{}", std::process::id()));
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
}

//! The CLI's run handling: a flag overrides a config file only when given, `train --resume`
//! resumes the run with its own saved config, episode files are evaluated and checked, thread
//! counts are capped, a batch job prints plain progress lines, and `--help` lists every verb.

mod common;

use common::aprr;
use std::path::{Path, PathBuf};
use std::process::Command;

/// [`common::scratch`]'s folder, made.
fn tmp(name: &str) -> (tempfile::TempDir, PathBuf) {
    let (root, d) = common::scratch(name);
    std::fs::create_dir_all(&d).unwrap();
    (root, d)
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn a_config_files_max_steps_holds_unless_the_flag_is_given() {
    let (_d_scratch, d) = tmp("precedence");
    let config = d.join("sim.toml");
    std::fs::write(&config, "[episode]\nmax_steps = 30\n").unwrap();
    let out = d.join("run");
    let args = [
        "eval",
        "--agent",
        "rule",
        "--episodes",
        "1",
        "--threads",
        "1",
    ];
    let (ok, text) = aprr(&[&args[..], &["--config", s(&config), "--out", s(&out)]].concat());
    assert!(ok, "{text}");
    let run = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(run.contains("\"max_steps\": 30"), "{run}");
    let steps = std::fs::read_to_string(out.join("episodes.jsonl")).unwrap();
    assert!(steps.contains("\"steps\":30"), "{steps}");
    // The flag, when given, wins; into the same directory it is another run, refused by name.
    let (ok, text) = aprr(
        &[
            &args[..],
            &[
                "--config",
                s(&config),
                "--max-steps",
                "20",
                "--out",
                s(&out),
            ],
        ]
        .concat(),
    );
    assert!(!ok && text.contains("max_steps (30 vs 20)"), "{text}");
    let other = d.join("run20");
    let (ok, text) = aprr(
        &[
            &args[..],
            &[
                "--config",
                s(&config),
                "--max-steps",
                "20",
                "--out",
                s(&other),
            ],
        ]
        .concat(),
    );
    assert!(ok, "{text}");
    let run = std::fs::read_to_string(other.join("run.json")).unwrap();
    assert!(run.contains("\"max_steps\": 20"), "{run}");
    // Not on a terminal: plain progress lines.
    assert!(text.contains("Rule* + gt: 1/1 episodes"), "{text}");
}

#[test]
fn an_episode_file_is_evaluated_and_a_bad_one_is_refused_naming_the_line() {
    let (_d_scratch, d) = tmp("file");
    let file = d.join("ep.jsonl");
    let (ok, text) = aprr(&["episodes", "--split", "val", "--save", s(&file)]);
    assert!(ok, "{text}");
    let text = std::fs::read_to_string(&file).unwrap();
    let two: String = text.lines().take(3).map(|l| format!("{l}\n")).collect();
    std::fs::write(&file, &two).unwrap();
    let out = d.join("run");
    let (ok, log) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--max-steps",
        "20",
        "--threads",
        "1",
        "--episodes-file",
        s(&file),
        "--out",
        s(&out),
    ]);
    assert!(ok, "{log}");
    assert_eq!(
        std::fs::read_to_string(out.join("episodes.jsonl"))
            .unwrap()
            .lines()
            .count(),
        2
    );
    let run = std::fs::read_to_string(out.join("run.json")).unwrap();
    assert!(run.contains("ep.jsonl (sha256 "), "{run}");
    let (ok, stats) = aprr(&["episodes", "--file", s(&file), "--json"]);
    assert!(ok && stats.contains("\"episodes\":2"), "{stats}");
    // A duplicate id is refused naming the line.
    let dup = format!("{two}{}\n", two.lines().nth(1).unwrap());
    std::fs::write(&file, dup).unwrap();
    let (ok, e) = aprr(&["episodes", "--file", s(&file)]);
    assert!(
        !ok && e.contains("ep.jsonl:4:") && e.contains("used twice"),
        "{e}"
    );
}

#[test]
fn train_resume_uses_the_runs_own_config() {
    let (_d_scratch, d) = tmp("resume");
    let config = d.join("tiny.toml");
    std::fs::write(
        &config,
        "num_envs = 2\nrollout_steps = 4\ntotal_env_steps = 8\n\n[optimizer]\nminibatches = 1\n\n\
         [net]\nhidden = 16\nimage_features = 16\n\n[task]\nmax_steps = 20\n",
    )
    .unwrap();
    let out = d.join("run");
    let (ok, text) = aprr(&[
        "train",
        "--config",
        s(&config),
        "--out",
        s(&out),
        "--threads",
        "1",
    ]);
    assert!(ok, "{text}");
    assert!(
        text.contains("update 1 (ppo)"),
        "plain progress lines: {text}"
    );
    // Resume for more steps without --config: the run's own config.toml (hidden 16), not the
    // default rl_star.toml (hidden 128, which would not fit the checkpoint).
    let (ok, text) = aprr(&[
        "train",
        "--out",
        s(&out),
        "--resume",
        "--total-env-steps",
        "16",
        "--threads",
        "1",
    ]);
    assert!(ok, "{text}");
    assert!(text.contains("2 updates, 16 env steps"), "{text}");
    let saved = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(
        saved.contains("hidden = 16") && saved.contains("total_env_steps = 16"),
        "{saved}"
    );
}

#[test]
fn thread_counts_are_capped_and_help_lists_every_verb() {
    let (_d_scratch, d) = tmp("threads");
    let (ok, text) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--episodes",
        "1",
        "--max-steps",
        "5",
        "--threads",
        "10000",
        "--out",
        s(&d.join("run")),
    ]);
    assert!(
        ok && text.contains("--threads 10000 is more than the"),
        "{text}"
    );
    let (ok, help) = aprr(&["--help"]);
    assert!(ok, "{help}");
    for verb in [
        "episodes",
        "render",
        "eval",
        "table",
        "train",
        "calibrate-detector",
        "collect",
        "curve",
        "bench",
    ] {
        assert!(help.contains(verb), "{verb}: {help}");
    }
    let (ok, e) = aprr(&[
        "eval",
        "--agent",
        "rule",
        "--split",
        "train",
        "--episodes",
        "1000000000000",
        "--out",
        s(&d),
    ]);
    assert!(!ok && e.contains("at most 100000"), "{e}");
}

#[test]
fn the_shipped_weights_are_found_outside_the_repository() {
    let (_d_scratch, d) = tmp("elsewhere");
    let out = Command::new(env!("CARGO_BIN_EXE_aprr"))
        .current_dir(&d)
        .args([
            "eval",
            "--agent",
            "rl",
            "--episodes",
            "1",
            "--max-steps",
            "5",
            "--threads",
            "1",
            "--out",
            "run",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{text}");
    let run = std::fs::read_to_string(d.join("run/run.json")).unwrap();
    assert!(run.contains("rl_star.safetensors"), "{run}");
}

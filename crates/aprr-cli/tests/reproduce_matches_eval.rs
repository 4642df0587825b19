//! `aprr reproduce` runs each row as the `aprr eval` of that row: the same episode lines (wall
//! times aside), also for a row that shares its exploration with another (Rule* and Rule* with
//! the greedy last mile run as one pass); a resumed reproduce writes the same tables. (A row the
//! project lacks is listed as not available, never dropped: `cmd_reproduce`'s unit tests.)

mod common;
use common::aprr;
use std::path::Path;

/// The episode lines of a run directory without their wall times.
fn episode_lines(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("episodes.jsonl"))
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut().unwrap().remove("wall_s");
            v
        })
        .collect()
}

/// Runs `aprr eval` with `agent_args` on the first 2 val episodes into a fresh directory `name`
/// and checks that its episode lines are those of the reproduce row `row` under `out`.
fn assert_row_equals_eval(out: &Path, row: &str, name: &str, agent_args: &[&str]) {
    let (_eval_scratch, eval) = common::scratch(name);
    let mut args = vec!["eval"];
    args.extend_from_slice(agent_args);
    args.extend([
        "--split",
        "val",
        "--episodes",
        "2",
        "--out",
        eval.to_str().unwrap(),
    ]);
    let (ok, text) = aprr(&args);
    assert!(ok, "{text}");
    assert_eq!(episode_lines(&out.join(row)), episode_lines(&eval), "{row}");
}

#[test]
fn reproduce_rows_equal_their_eval_runs_and_resume_to_the_same_tables() {
    let (_out_scratch, out) = common::scratch("tables");
    let config = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs/uniteam.toml");
    let reproduce = [
        "reproduce",
        "--tables",
        "1,2",
        "--rows",
        "uniteam,rule,aprr-explore,rule-greedy-lm",
        "--episodes",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    let (ok, text) = aprr(&reproduce);
    assert!(ok, "{text}");
    let config = config.to_str().unwrap();
    let uniteam = [
        "--agent",
        "rule",
        "--agent-config",
        config,
        "--name",
        "UniTeam",
        "--perception",
        "sim-detector",
    ];
    assert_row_equals_eval(&out, "runs/uniteam-det", "eval", &uniteam);
    assert_row_equals_eval(
        &out,
        "runs/rule-greedy-lm-det",
        "eval-greedy",
        &[
            "--agent",
            "rule",
            "--last-mile",
            "greedy-confidence",
            "--perception",
            "sim-detector",
        ],
    );
    // APRR's row samples from A_final with the shipped weights: what `--agent aprr` does.
    assert_row_equals_eval(
        &out,
        "runs/aprr-explore-gt",
        "eval-aprr",
        &["--agent", "aprr"],
    );
    let tables = std::fs::read_to_string(out.join("tables.md")).unwrap();
    assert!(
        tables.contains("| APRR exploration (Rule*'s approach) (ours) | sim-det | "),
        "{tables}"
    );
    assert!(
        tables.contains("| Rule* > UniTeam (SR) | sim-det |"),
        "{tables}"
    );
    assert!(out.join("tables.png").is_file());
    let json = std::fs::read_to_string(out.join("tables.json")).unwrap();
    let timing = || -> (f64, f64) {
        let t: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("timing.json")).unwrap())
                .unwrap();
        let row = t["runs/uniteam-det"]["episode_wall_s"].as_f64().unwrap();
        assert_eq!(
            t["runs/rule-greedy-lm-det"]["shared_with"][0],
            "runs/rule-det"
        );
        (row, t["episode_wall_s"].as_f64().unwrap())
    };
    let first = timing();
    let (ok, text) = aprr(&reproduce);
    assert!(ok, "{text}");
    // A resumed row runs nothing, and still reports what its episodes cost.
    assert!(first.0 > 0.0 && first.1 >= first.0, "{first:?}");
    assert_eq!(timing(), first);
    assert_eq!(
        std::fs::read_to_string(out.join("tables.json")).unwrap(),
        json
    );
    assert_eq!(
        std::fs::read_to_string(out.join("tables.md")).unwrap(),
        tables
    );
    let (ok, text) = aprr(&[
        "reproduce",
        "--rows",
        "nope",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        !ok && text.contains("no row `nope`; the rows are fbe, polo"),
        "{text}"
    );
}

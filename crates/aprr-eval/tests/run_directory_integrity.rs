//! A run directory never mixes, loses or silently corrupts results: a resume with another agent or
//! split is refused naming the fields, a failing evaluation leaves every result in place, a
//! smaller request keeps the rest, two evaluations cannot share a directory, a duplicate record is
//! an error, and `--force-new` moves the old run aside. Homes passed in by the caller give the
//! same episodes as the evaluation's own, and homes of another simulator config are refused.

mod common;

use aprr_agent::AgentKind;
use aprr_eval::{EvalConfig, evaluate, read_results};
use aprr_perception::PerceptionMode;
use aprr_sim::{Episode, HomeLibrary, SimConfig, val_episodes};
use std::path::PathBuf;
use std::sync::Arc;

fn config(out: PathBuf, agent: AgentKind) -> EvalConfig {
    common::eval_config(out, agent, PerceptionMode::Gt, 2, 60)
}

fn episodes(n: usize) -> Vec<Episode> {
    let lib = HomeLibrary::new(SimConfig::default());
    val_episodes(&lib).unwrap()[..n].to_vec()
}

fn lines(dir: &std::path::Path) -> String {
    std::fs::read_to_string(dir.join("episodes.jsonl")).unwrap()
}

#[test]
fn a_resume_with_another_agent_split_or_config_is_refused_naming_the_fields() {
    let (_dir_scratch, dir) = common::scratch("mixed");
    let eps = episodes(2);
    evaluate(&config(dir.clone(), AgentKind::Rule), "val", &eps).unwrap();
    let before = lines(&dir);
    let e = evaluate(&config(dir.clone(), AgentKind::Fbe), "val", &eps)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("holds another run") && e.contains("agent (\"rule\" vs \"fbe\")"),
        "{e}"
    );
    assert!(e.contains("agent_config.panorama_turns"), "{e}");
    let e = evaluate(&config(dir.clone(), AgentKind::Rule), "train", &eps)
        .unwrap_err()
        .to_string();
    assert!(e.contains("split (\"val\" vs \"train\")"), "{e}");
    let mut longer = config(dir.clone(), AgentKind::Rule);
    longer.sim.episode.max_steps = 61;
    let e = evaluate(&longer, "val", &eps).unwrap_err().to_string();
    assert!(
        e.contains("max_steps (60 vs 61)") && e.contains("sim_config.episode.max_steps"),
        "{e}"
    );
    assert_eq!(lines(&dir), before, "a refused resume writes nothing");
    // --force-new moves the old run aside and starts over.
    let fresh = EvalConfig {
        force_new: true,
        ..config(dir.clone(), AgentKind::Fbe)
    };
    let s = evaluate(&fresh, "val", &eps).unwrap();
    assert_eq!((s.agent.as_str(), s.episodes), ("FBE", 2));
    assert_eq!(
        std::fs::read_to_string(dir.join("previous-1/episodes.jsonl")).unwrap(),
        before
    );
}

#[test]
fn a_failing_evaluation_and_a_smaller_request_keep_every_result() {
    let (_dir_scratch, dir) = common::scratch("keep");
    evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(4)).unwrap();
    let before = lines(&dir);
    assert_eq!(before.lines().count(), 4);
    // RL* with a missing checkpoint fails before touching the directory.
    let e = evaluate(&config(dir.clone(), AgentKind::Rl), "val", &episodes(4))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no such RL checkpoint"), "{e}");
    assert_eq!(lines(&dir), before);
    // Two of the four: the summary is of those two, the file keeps all four.
    let s = evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(2)).unwrap();
    assert_eq!(s.episodes, 2);
    assert_eq!(lines(&dir), before);
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(
        summary.contains("\"episodes\": 2") && summary.contains("\"run\""),
        "{summary}"
    );
}

#[test]
fn two_evaluations_cannot_share_a_directory_and_duplicates_are_errors() {
    let (_dir_scratch, dir) = common::scratch("lock");
    std::fs::create_dir_all(&dir).unwrap();
    let lock = aprr_run_dir::RunLock::acquire(&dir).unwrap();
    let e = evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("in use by process"), "{e}");
    drop(lock);
    evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(2)).unwrap();
    assert!(
        !dir.join(aprr_run_dir::LOCK_FILE).exists(),
        "released at the end"
    );
    // A line written twice (as two unlocked writers once did) is an error, not an extra episode.
    let text = lines(&dir);
    let first = text.lines().next().unwrap();
    std::fs::write(dir.join("episodes.jsonl"), format!("{text}{first}\n")).unwrap();
    let e = read_results(&dir.join("episodes.jsonl"))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("episodes.jsonl:3") && e.contains("recorded twice"),
        "{e}"
    );
    let e = evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(2))
        .unwrap_err()
        .to_string();
    assert!(e.contains("recorded twice"), "{e}");
}

#[test]
fn results_without_a_manifest_are_not_resumed() {
    let (_dir_scratch, dir) = common::scratch("legacy");
    evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(1)).unwrap();
    std::fs::remove_file(dir.join("run.json")).unwrap();
    let e = evaluate(&config(dir.clone(), AgentKind::Rule), "val", &episodes(1))
        .unwrap_err()
        .to_string();
    assert!(e.contains("without a run manifest"), "{e}");
}

/// The lines of `episodes.jsonl` without their wall times.
fn without_walls(text: &str) -> Vec<serde_json::Value> {
    text.lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v.as_object_mut()
                .unwrap()
                .retain(|k, _| !k.contains("wall"));
            v
        })
        .collect()
}

#[test]
fn homes_passed_in_give_the_same_episodes_and_another_configs_are_refused() {
    let ((_own_scratch, own), (_passed_scratch, passed)) = (
        common::scratch("homes-own"),
        common::scratch("homes-passed"),
    );
    let eps = episodes(2);
    evaluate(&config(own.clone(), AgentKind::Rule), "val", &eps).unwrap();
    let mut c = config(passed.clone(), AgentKind::Rule);
    c.homes = Some(Arc::new(HomeLibrary::new(c.sim.clone())));
    evaluate(&c, "val", &eps).unwrap();
    assert_eq!(without_walls(&lines(&own)), without_walls(&lines(&passed)));
    let mut other = c.sim.clone();
    other.episode.max_steps += 1;
    c.homes = Some(Arc::new(HomeLibrary::new(other)));
    let e = evaluate(&c, "val", &eps).unwrap_err().to_string();
    assert!(e.contains("another simulator config"), "{e}");
}

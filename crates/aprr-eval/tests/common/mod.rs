//! Shared fixtures of the evaluator's integration tests: the goal and the one-room home of the
//! hand-built tests, and an evaluation config.

#![allow(dead_code)] // each test file uses a part

use aprr_agent::AgentKind;
use aprr_eval::{EvalConfig, PerceptionConfig};
use aprr_perception::PerceptionMode;
use aprr_types::{Goal, ObjectCategory, ReceptacleCategory};
use std::path::PathBuf;

/// Cup on a table, then to the shelves.
pub fn goal() -> Goal {
    Goal {
        object: ObjectCategory::from_name("cup").unwrap(),
        start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
        goal_receptacle: ReceptacleCategory::from_name("shelves").unwrap(),
    }
}

/// 0.5 m cells: a 7 m x 4 m room, a table with a cup at its right end (the cup at (6.75, 2.75)).
pub const ROOM: &str = "
################
#..............#
#..............#
#..............#
#...........To.#
#...........TT.#
#..............#
#..............#
#..............#
################
";

/// An evaluation of `agent` with `mode` perception into `out`, `threads` workers, episodes of at
/// most `max_steps`, the RL checkpoint missing.
pub fn eval_config(
    out: PathBuf,
    agent: AgentKind,
    mode: PerceptionMode,
    threads: usize,
    max_steps: u32,
) -> EvalConfig {
    let mut config = EvalConfig::defaults(agent, PerceptionConfig::of_mode(mode), out);
    config.sim.episode.max_steps = max_steps;
    config.checkpoint = PathBuf::from("no/such/checkpoint.safetensors");
    config.rl_actions = aprr_policy::ActionSelection::Sample;
    config.threads = threads;
    config.episode_source = "the val split".into();
    config.binary = "test".into();
    config
}

/// Folder `name`, not yet made, inside a scratch folder that is removed when the returned guard
/// drops.
pub fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join(name);
    (root, d)
}

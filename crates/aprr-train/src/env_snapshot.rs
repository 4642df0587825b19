//! The snapshot a task's environments resume from (`VecEnv::snapshot`): per environment the
//! number of the episode (or start) it runs, its return so far and the actions it took, and the
//! stream's next number; restoring replays the actions.

use crate::error::{TrainError, TrainResult};
use aprr_types::Action;
use serde_json::{Value, json};

/// One environment's part of a snapshot.
pub(crate) struct EnvPlan {
    /// The episode's (or start's) number in the run's stream.
    pub number: u64,
    /// The return so far.
    pub episode_return: f32,
    /// The actions taken since it began.
    pub actions: Vec<Action>,
}

/// The snapshot of `plans` with the stream's `next` number, under the task's key names
/// (`next_key` for the next number, `key` for each environment's).
pub(crate) fn write_snapshot<'a>(
    next_key: &str,
    next: u64,
    key: &str,
    plans: impl Iterator<Item = (u64, f32, &'a [Action])>,
) -> Value {
    let envs: Vec<Value> = plans
        .map(|(number, ret, actions)| {
            json!({
                key: number,
                "return": ret,
                "actions": actions.iter().map(|a| a.index()).collect::<Vec<_>>(),
            })
        })
        .collect();
    json!({ next_key: next, "envs": envs })
}

/// The next number and the `n` environments' plans of a snapshot written by
/// [`write_snapshot`]; `what` names the task in errors.
pub(crate) fn read_snapshot(
    snapshot: &Value,
    what: &str,
    (next_key, key): (&str, &str),
    n: usize,
) -> TrainResult<(u64, Vec<EnvPlan>)> {
    let bad = |m: String| TrainError::Config {
        field: format!("{what} snapshot"),
        message: m,
    };
    let next = snapshot[next_key]
        .as_u64()
        .ok_or_else(|| bad(format!("{next_key} missing")))?;
    let envs = snapshot["envs"]
        .as_array()
        .filter(|a| a.len() == n)
        .ok_or_else(|| bad(format!("expected {n} environments")))?;
    let mut plans = Vec::with_capacity(n);
    for e in envs {
        let number = e[key]
            .as_u64()
            .ok_or_else(|| bad(format!("{key} missing")))?;
        let actions = e["actions"]
            .as_array()
            .ok_or_else(|| bad("actions missing".into()))?
            .iter()
            .map(|a| a.as_u64().and_then(|i| Action::from_index(i as usize)))
            .collect::<Option<_>>()
            .ok_or_else(|| bad("bad action index".into()))?;
        plans.push(EnvPlan {
            number,
            episode_return: e["return"].as_f64().unwrap_or(0.0) as f32,
            actions,
        });
    }
    Ok((next, plans))
}

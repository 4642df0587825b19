//! `_aprr.evaluate`: the evaluator of `aprr eval` (resumable, the same files) on a built-in
//! agent (run in Rust, `threads` at a time) or on a Python agent (one thread, the GIL held only
//! while it acts).

use crate::builtin_agent::BuiltinAgent;
use crate::env_spec::{parse_perception, parse_split};
use crate::error::{AprrPyError, AprrPyResult, guarded};
use crate::python_agent::PythonAgent;
use aprr_agent::AgentKind;
use aprr_eval::{EvalConfig, ExternalAgent, PerceptionConfig};
use aprr_sim::{Episode, HomeLibrary, SimConfig, train_episode, val_episodes};
use aprr_types::Split;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// Evaluates `agent` on `split` (the first `first` episodes, or those with the ids `ids`, or
/// all 400 of val) with `perception`, into `out`; returns the summary as JSON.
#[pyfunction]
#[pyo3(signature = (agent, split, perception, out, first=None, ids=None, threads=1, force_new=false))]
#[allow(clippy::too_many_arguments)]
pub fn evaluate(
    py: Python<'_>,
    agent: Bound<'_, PyAny>,
    split: &str,
    perception: &str,
    out: PathBuf,
    first: Option<usize>,
    ids: Option<Vec<u32>>,
    threads: usize,
    force_new: bool,
) -> PyResult<String> {
    let split = parse_split(split)?;
    let mode = parse_perception(Some(perception))?.ok_or_else(|| {
        AprrPyError::Invalid("perception: an evaluation needs \"gt\" or \"sim-detector\"".into())
    })?;
    let builtin = agent.cast::<BuiltinAgent>().ok().map(|a| a.borrow().spec());
    let mut config = match &builtin {
        Some((kind, checkpoint)) => {
            let mut c = EvalConfig::defaults(*kind, PerceptionConfig::of_mode(mode), out);
            c.checkpoint = checkpoint.clone();
            c.threads = threads;
            c
        }
        None => {
            let name = agent.get_type().name()?.to_string();
            let object = agent.clone().unbind();
            let make = move || -> aprr_eval::EvalResult<Box<dyn aprr_agent::Agent>> {
                let handle = Python::attach(|py| object.clone_ref(py));
                Ok(Box::new(PythonAgent::new(handle)))
            };
            let mut c = EvalConfig::defaults(AgentKind::Rule, PerceptionConfig::of_mode(mode), out);
            c.external = Some(ExternalAgent {
                name,
                make: Arc::new(make),
            });
            c
        }
    };
    config.force_new = force_new;
    config.binary = format!("aprr-py {}", env!("CARGO_PKG_VERSION"));
    let summary = py.detach(|| {
        guarded(|| {
            let (episodes, source) = episode_list(split, first, ids.as_deref())?;
            config.episode_source = source;
            let s = aprr_eval::evaluate(&config, split_name(split), &episodes)?;
            serde_json::to_string(&s).map_err(|e| AprrPyError::Invalid(e.to_string()))
        })
    })?;
    Ok(summary)
}

fn split_name(split: Split) -> &'static str {
    match split {
        Split::Train => "train",
        Split::Val => "val",
    }
}

/// The episodes of a request and their description for the run manifest (as `aprr eval`).
fn episode_list(
    split: Split,
    first: Option<usize>,
    ids: Option<&[u32]>,
) -> AprrPyResult<(Vec<Episode>, String)> {
    let library = HomeLibrary::new(SimConfig::default());
    let (mut list, source) = match split {
        Split::Val => (val_episodes(&library)?, "the val split".to_string()),
        Split::Train => {
            let n = first
                .or_else(|| ids.and_then(|i| i.iter().max()).map(|&m| m as usize + 1))
                .ok_or_else(|| {
                    AprrPyError::Invalid(
                        "episodes: the train split needs a number of episodes".into(),
                    )
                })?;
            let list = (0..n as u64)
                .map(|k| train_episode(&library, 0, k))
                .collect::<Result<Vec<_>, _>>()?;
            (list, "the train split, seed 0".to_string())
        }
    };
    if let Some(n) = first {
        list.truncate(n);
    }
    if let Some(ids) = ids {
        let missing: Vec<_> = ids
            .iter()
            .filter(|&&i| !list.iter().any(|e| e.id.0 == i))
            .collect();
        if !missing.is_empty() {
            return Err(AprrPyError::Invalid(format!(
                "episodes: no episodes with ids {missing:?}"
            )));
        }
        list.retain(|e| ids.contains(&e.id.0));
    }
    Ok((list, source))
}

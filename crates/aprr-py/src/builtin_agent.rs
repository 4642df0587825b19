//! `_aprr.BuiltinAgent`: Rule*, FBE, RL* or APRR's exploration as a habitat-style Python agent (`reset()`,
//! `act(observations) -> action`), for comparison and as a teacher. `aprr.evaluate` runs a
//! built-in agent in Rust directly (the same episodes.jsonl as `aprr eval`).

use crate::error::{AprrPyError, AprrPyResult, guarded};
use crate::percept_of_dict::percept_of_dict;
use aprr_agent::{Agent, AgentKind, Percept, RuleAgent, RuleConfig};
use aprr_eval::shipped_checkpoint;
use aprr_policy::{ActionSelection, AprrAgent, LambdaMode, RlAgent};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The agents a Python user can build here.
pub fn builtin_kind(kind: &str) -> AprrPyResult<AgentKind> {
    match kind {
        "rule" => Ok(AgentKind::Rule),
        "fbe" => Ok(AgentKind::Fbe),
        "rl" => Ok(AgentKind::Rl),
        "aprr" => Ok(AgentKind::Aprr),
        other => Err(AprrPyError::Invalid(format!(
            "kind: {other:?} is not a built-in agent here; expected \"rule\" (Rule*), \"fbe\", \
             \"rl\" (RL*, with a checkpoint) or \"aprr\" (APRR's exploration, with a checkpoint)"
        ))),
    }
}

/// Builds the agent of `kind` (`checkpoint` for RL* and APRR; APRR as `aprr eval --agent aprr`
/// runs it: the learned lambda, actions sampled from A_final, Rule*'s default config as its Rule
/// Model).
pub fn make_builtin(kind: AgentKind, checkpoint: &Path) -> AprrPyResult<Box<dyn Agent>> {
    let invalid = |e: &dyn std::fmt::Display| AprrPyError::Invalid(e.to_string());
    Ok(match kind {
        AgentKind::Rule => {
            Box::new(RuleAgent::new(RuleConfig::default()).map_err(|e| invalid(&e))?)
        }
        AgentKind::Fbe => Box::new(RuleAgent::new(RuleConfig::fbe()).map_err(|e| invalid(&e))?),
        _ => {
            if !checkpoint.exists() {
                return Err(AprrPyError::Invalid(format!(
                    "checkpoint: {} does not exist (the shipped {} is {} in the repository)",
                    checkpoint.display(),
                    if kind == AgentKind::Aprr {
                        "APRR"
                    } else {
                        "RL*"
                    },
                    shipped_checkpoint(kind).display()
                )));
            }
            if kind == AgentKind::Aprr {
                return Ok(Box::new(
                    AprrAgent::from_checkpoint(
                        checkpoint,
                        RuleConfig::default(),
                        LambdaMode::Learned,
                        ActionSelection::Auto,
                    )
                    .map_err(|e| invalid(&e))?,
                ));
            }
            Box::new(
                RlAgent::from_checkpoint(checkpoint, ActionSelection::Auto)
                    .map_err(|e| invalid(&e))?,
            )
        }
    })
}

/// A built-in agent (see the module docs).
#[pyclass(module = "aprr._aprr")]
pub struct BuiltinAgent {
    kind: AgentKind,
    checkpoint: PathBuf,
    state: Mutex<State>,
}

struct State {
    agent: Box<dyn Agent>,
    /// Steps since `reset()`; the goal is read from the first observation.
    steps: u32,
}

#[pymethods]
impl BuiltinAgent {
    #[new]
    #[pyo3(signature = (kind, checkpoint=None))]
    fn new(kind: &str, checkpoint: Option<PathBuf>) -> PyResult<Self> {
        let kind = builtin_kind(kind)?;
        let checkpoint = checkpoint.unwrap_or_else(|| shipped_checkpoint(kind));
        let agent = guarded(|| make_builtin(kind, &checkpoint))?;
        Ok(Self {
            kind,
            checkpoint,
            state: Mutex::new(State { agent, steps: 0 }),
        })
    }

    /// `"rule"`, `"fbe"`, `"rl"` or `"aprr"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind.name()
    }

    /// The RL* or APRR checkpoint (unused by Rule* and FBE).
    #[getter]
    fn checkpoint(&self) -> PathBuf {
        self.checkpoint.clone()
    }

    /// Starts a new episode (the goal comes with the first observation).
    fn reset(&self) {
        self.lock().steps = 0;
    }

    /// The action for `observations` (an `ObjectNavEnv` observation with the goal masks).
    fn act(&self, observations: &Bound<'_, PyDict>) -> PyResult<i64> {
        let mut state = self.lock();
        let action = guarded(|| {
            let (obs, detections) = percept_of_dict(observations, state.steps)?;
            if state.steps == 0 {
                state.agent.reset(obs.goal);
            }
            state.steps += 1;
            let a = state.agent.act(&Percept {
                observation: &obs,
                detections: &detections,
            });
            Ok(a)
        })?;
        Ok(action.index() as i64)
    }
}

impl BuiltinAgent {
    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Its kind and checkpoint, for the evaluator.
    pub fn spec(&self) -> (AgentKind, PathBuf) {
        (self.kind, self.checkpoint.clone())
    }
}

//! A Python agent (any object with `reset()` and `act(observations) -> int`) as a Rust
//! [`Agent`], so `aprr.evaluate` runs it through the same evaluator as `aprr eval`. A Python
//! exception in `act` ends the evaluation with that error (the episode is not recorded).

use crate::obs_arrays::ObsArrays;
use aprr_agent::{Agent, Percept};
use aprr_perception::Vocabulary;
use aprr_types::{Action, Goal};
use pyo3::prelude::*;

/// A Python agent.
pub struct PythonAgent {
    agent: Py<PyAny>,
    vocabulary: Option<Vocabulary>,
    failure: Option<String>,
}

impl PythonAgent {
    /// Wraps `agent`.
    pub fn new(agent: Py<PyAny>) -> Self {
        Self {
            agent,
            vocabulary: None,
            failure: None,
        }
    }

    fn fail(&mut self, e: impl std::fmt::Display) -> Action {
        self.failure.get_or_insert_with(|| e.to_string());
        Action::Stop
    }
}

impl Agent for PythonAgent {
    fn reset(&mut self, goal: Goal) {
        self.vocabulary = Some(Vocabulary::for_goal(goal));
        if let Err(e) = Python::attach(|py| self.agent.call_method0(py, "reset").map(drop)) {
            self.fail(format!("reset(): {e}"));
        }
    }

    fn act(&mut self, percept: &Percept<'_>) -> Action {
        let obs = percept.observation;
        let (h, w) = (obs.depth.height, obs.depth.width);
        let vocabulary = self
            .vocabulary
            .get_or_insert_with(|| Vocabulary::for_goal(obs.goal));
        let mut arrays = ObsArrays::new(1, h, w, true);
        arrays.slots()[0].write(obs, percept.detections, vocabulary);
        let result = Python::attach(|py| -> PyResult<i64> {
            let dict = arrays.into_dict(py, false)?;
            self.agent
                .call_method1(py, "act", (dict,))?
                .extract::<i64>(py)
        });
        match result {
            Ok(a) => match usize::try_from(a).ok().and_then(Action::from_index) {
                Some(action) => action,
                None => self.fail(format!(
                    "act() returned {a}; expected 0 (STOP), 1 (MOVE_FORWARD), 2 (TURN_LEFT) or \
                     3 (TURN_RIGHT)"
                )),
            },
            Err(e) => self.fail(format!("act(): {e}")),
        }
    }

    fn take_failure(&mut self) -> Option<String> {
        self.failure.take()
    }
}

//! The crate's error, and how it reaches Python: a bad argument is a `ValueError`, anything
//! else a `RuntimeError`, always with the Rust message; a panic never crosses into Python.

use pyo3::PyErr;
use pyo3::exceptions::{PyRuntimeError, PyValueError};

/// What can go wrong in the bindings.
#[derive(Debug, thiserror::Error)]
pub enum AprrPyError {
    /// From the simulator.
    #[error(transparent)]
    Sim(#[from] aprr_sim::SimError),
    /// From perception.
    #[error(transparent)]
    Perception(#[from] aprr_perception::PerceptionError),
    /// From the evaluator.
    #[error(transparent)]
    Eval(#[from] aprr_eval::EvalError),
    /// A bad argument from Python.
    #[error("{0}")]
    Invalid(String),
    /// A panic inside Rust, caught at the boundary.
    #[error("internal error (a bug in aprr, please report it): {0}")]
    Panic(String),
}

/// Result alias of the bindings.
pub type AprrPyResult<T> = Result<T, AprrPyError>;

impl From<AprrPyError> for PyErr {
    fn from(e: AprrPyError) -> PyErr {
        match &e {
            AprrPyError::Invalid(_)
            | AprrPyError::Eval(aprr_eval::EvalError::Invalid(_))
            | AprrPyError::Sim(aprr_sim::SimError::Config { .. })
            | AprrPyError::Perception(aprr_perception::PerceptionError::Config { .. }) => {
                PyValueError::new_err(e.to_string())
            }
            _ => PyRuntimeError::new_err(e.to_string()),
        }
    }
}

/// Runs `f`, turning a panic into [`AprrPyError::Panic`].
pub fn guarded<T>(f: impl FnOnce() -> AprrPyResult<T>) -> AprrPyResult<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or_else(|payload| {
        let message = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "a panic without a message".into());
        Err(AprrPyError::Panic(message))
    })
}

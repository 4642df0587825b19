//! The evaluation error type.

use thiserror::Error;

/// Evaluation errors, naming what was wrong.
#[derive(Debug, Error)]
pub enum EvalError {
    /// From the simulator.
    #[error(transparent)]
    Sim(#[from] aprr_sim::SimError),
    /// From perception.
    #[error(transparent)]
    Perception(#[from] aprr_perception::PerceptionError),
    /// From the map.
    #[error(transparent)]
    Map(#[from] aprr_map::MapError),
    /// From a learned agent.
    #[error(transparent)]
    Policy(#[from] aprr_policy::PolicyError),
    /// A bad request (unknown agent, zero episodes, ...).
    #[error("{0}")]
    Invalid(String),
    /// The agent failed while acting (an external agent's error, e.g. a Python exception).
    #[error("the agent failed in episode {episode}: {message}")]
    Agent {
        /// The episode id.
        episode: u32,
        /// The agent's message.
        message: String,
    },
    /// File-system failure.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// Result alias of evaluation.
pub type EvalResult<T> = Result<T, EvalError>;

/// Maps an I/O error on `path`.
pub(crate) fn io_error(path: &std::path::Path) -> impl Fn(std::io::Error) -> EvalError + '_ {
    move |e| EvalError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

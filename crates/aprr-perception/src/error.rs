//! The perception error type.

use thiserror::Error;

/// Everything that can go wrong in perception, naming what was expected.
#[derive(Debug, Error)]
pub enum PerceptionError {
    /// A bad detector configuration value.
    #[error("detector config `{field}`: {message}")]
    Config {
        /// Field (or file) at fault.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A tensor or image of the wrong shape.
    #[error("{what} has shape {got:?}, expected {expected}")]
    Shape {
        /// Which tensor.
        what: String,
        /// Its shape.
        got: Vec<usize>,
        /// What was expected.
        expected: String,
    },
    /// A model file problem (missing, unreadable, not a valid model).
    #[error("model {path}: {message}")]
    Model {
        /// The path.
        path: String,
        /// What went wrong.
        message: String,
    },
    /// An unknown perception mode name.
    #[error("unknown perception `{0}`: expected `gt`, `sim-detector` or `onnx`")]
    UnknownMode(String),
}

/// Result alias of perception.
pub type PerceptionResult<T> = Result<T, PerceptionError>;

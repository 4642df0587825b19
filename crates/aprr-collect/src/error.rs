//! Errors of data collection.

use thiserror::Error;

/// What can go wrong while collecting detector data.
#[derive(Debug, Error)]
pub enum CollectError {
    /// A request that cannot be met (a val split, zero frames, an unsupported agent).
    #[error("{0}")]
    Invalid(String),
    /// A file could not be written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// Running the exploration agent failed.
    #[error(transparent)]
    Eval(#[from] aprr_eval::EvalError),
    /// The simulator refused.
    #[error(transparent)]
    Sim(#[from] aprr_sim::SimError),
}

/// Result of data collection.
pub type CollectResult<T> = Result<T, CollectError>;

/// Maps an I/O error on `path` into a [`CollectError`].
pub(crate) fn io_error<E: std::fmt::Display>(
    path: &std::path::Path,
) -> impl Fn(E) -> CollectError + '_ {
    move |e| CollectError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

//! Errors of the trainer.

/// What can go wrong while training.
#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// A configuration value is out of range or a config file does not parse.
    #[error("config {field}: {message}")]
    Config {
        /// The file or field.
        field: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A checkpoint to resume from is missing, corrupt or of another run.
    #[error("resume from {path}: {message}")]
    Resume {
        /// The checkpoint.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// The simulator failed.
    #[error(transparent)]
    Sim(#[from] aprr_sim::SimError),
    /// Perception failed.
    #[error(transparent)]
    Perception(#[from] aprr_perception::PerceptionError),
    /// The policy failed.
    #[error(transparent)]
    Policy(#[from] aprr_policy::PolicyError),
    /// The map failed.
    #[error(transparent)]
    Map(#[from] aprr_map::MapError),
}

/// Result alias of the crate.
pub type TrainResult<T> = Result<T, TrainError>;

/// A closure turning an I/O error on `path` into a [`TrainError`].
pub fn io_error<E: std::fmt::Display>(path: &std::path::Path) -> impl FnOnce(E) -> TrainError + '_ {
    move |e| TrainError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

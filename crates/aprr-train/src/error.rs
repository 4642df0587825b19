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
    /// An update produced a loss or gradient that is not a finite number (training diverged);
    /// the run stops before it would write a checkpoint, so the last good one stays.
    #[error(
        "update {update}: {field} is {value}, not a finite number: training diverged (lower the \
         learning rate or check the config); the last checkpoint written is the last good one"
    )]
    NonFinite {
        /// The update that diverged.
        update: u64,
        /// The statistic.
        field: &'static str,
        /// Its value.
        value: f32,
    },
    /// Another process holds the run directory, or a file of it could not be written.
    #[error(transparent)]
    RunDir(#[from] aprr_run_dir::RunDirError),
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

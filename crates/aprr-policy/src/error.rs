//! Errors of the policy crate.

/// What can go wrong loading, saving or running a policy.
#[derive(Debug, thiserror::Error)]
pub enum PolicyError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// What failed.
        message: String,
    },
    /// A checkpoint is not one this version reads (corrupt, wrong version or wrong shapes).
    #[error("checkpoint {path}: {message}")]
    Checkpoint {
        /// The file.
        path: String,
        /// What is wrong, naming the field and the expected value.
        message: String,
    },
    /// A configuration value is out of range.
    #[error("config: {0}")]
    Config(String),
    /// An observation does not fit the network.
    #[error("observation: {0}")]
    Observation(String),
}

/// Result alias of the crate.
pub type PolicyResult<T> = Result<T, PolicyError>;

//! The mapping error type.

use thiserror::Error;

/// Mapping and planning errors.
#[derive(Debug, Error)]
pub enum MapError {
    /// A bad configuration value.
    #[error("map config `{field}`: {message}")]
    Config {
        /// Field (or file).
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// An observation that does not fit the map's expectations.
    #[error("observation: {0}")]
    Observation(String),
}

/// Result alias of the map crate.
pub type MapResult<T> = Result<T, MapError>;

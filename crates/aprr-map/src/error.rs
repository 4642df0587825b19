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

impl MapError {
    /// A config error as read from `path` (the field is prefixed with the file).
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            MapError::Config { field, message } => MapError::Config {
                field: format!("{}: {field}", path.display()),
                message,
            },
            other => other,
        }
    }
}

/// Result alias of the map crate.
pub type MapResult<T> = Result<T, MapError>;

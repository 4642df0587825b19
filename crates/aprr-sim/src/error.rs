//! The simulator's error type.

use thiserror::Error;

/// Everything that can go wrong in the simulator, each naming what was wrong and what was expected.
#[derive(Debug, Error)]
pub enum SimError {
    /// A configuration value is out of range or malformed.
    #[error("config `{field}`: {message}")]
    Config {
        /// The field (or file) at fault.
        field: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A home index beyond the split's size.
    #[error("home {index} is out of range for split `{split}`: it has {count} homes (0..{count})")]
    HomeOutOfRange {
        /// The split.
        split: String,
        /// The index asked for.
        index: u32,
        /// Homes in the split.
        count: u32,
    },
    /// The generator could not build a valid home within its attempts.
    #[error("could not generate a valid home for {split} {index} after {attempts} attempts")]
    Generation {
        /// The split.
        split: String,
        /// Home index.
        index: u32,
        /// Attempts made.
        attempts: u32,
    },
    /// An episode that cannot run (no candidates, unreachable, ...).
    #[error("episode {episode}: {message}")]
    Episode {
        /// Episode id.
        episode: u32,
        /// What is wrong.
        message: String,
    },
    /// A malformed episode file.
    #[error("{path}:{line}: {message}")]
    EpisodeFile {
        /// File path.
        path: String,
        /// 1-based line number.
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// `step` without a running episode.
    #[error("step called {0}")]
    NotRunning(&'static str),
    /// File-system failure.
    #[error("{path}: {message}")]
    Io {
        /// The path.
        path: String,
        /// The OS message.
        message: String,
    },
}

/// Result alias of the simulator.
pub type SimResult<T> = Result<T, SimError>;

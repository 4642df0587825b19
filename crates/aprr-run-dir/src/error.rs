//! Errors of run-directory handling.

/// What can go wrong with a run directory.
#[derive(Debug, thiserror::Error)]
pub enum RunDirError {
    /// A file could not be read or written.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The OS message.
        message: String,
    },
    /// Another live process holds the directory.
    #[error(
        "{dir} is in use by process {pid} (lock file {lock}); wait for it to finish, or remove the \
         lock file if that process is not an aprr run"
    )]
    Locked {
        /// The run directory.
        dir: String,
        /// The holder.
        pid: u32,
        /// The lock file.
        lock: String,
    },
}

/// Result alias of the crate.
pub type RunDirResult<T> = Result<T, RunDirError>;

pub(crate) fn io_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> RunDirError + '_ {
    move |e| RunDirError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

//! A run directory's safety, shared by evaluation and training runs: every rewrite of a file goes
//! through a temporary file and an atomic rename ([`atomic_write`]), one process at a time holds
//! a directory ([`RunLock`]), content hashes identify configs and checkpoints ([`sha256_hex`]),
//! and starting over moves the old files aside instead of deleting them ([`move_aside`]).

mod atomic_write;
mod content_hash;
mod error;
mod move_aside;
mod run_lock;

pub use atomic_write::atomic_write;
pub use content_hash::{sha256_file, sha256_hex};
pub use error::{RunDirError, RunDirResult};
pub use move_aside::move_aside;
pub use run_lock::{LOCK_FILE, RunLock};

//! One process at a time in a run directory: a lock file holding the holder's pid, created
//! exclusively, removed when the lock is dropped. A lock left by a process that is no longer
//! running (killed with -9, a crash) is taken over with a notice on standard error.

use crate::error::{RunDirError, RunDirResult, io_error};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The lock file's name inside a run directory.
pub const LOCK_FILE: &str = ".aprr.lock";

/// An exclusive hold on a run directory, released on drop.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

impl RunLock {
    /// Takes the lock of `dir` (which must exist), or fails naming the live process holding it.
    pub fn acquire(dir: &Path) -> RunDirResult<Self> {
        let path = dir.join(LOCK_FILE);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    writeln!(f, "{}", std::process::id()).map_err(io_error(&path))?;
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path)
                        .ok()
                        .and_then(|t| t.trim().parse::<u32>().ok());
                    if let Some(pid) = holder.filter(|&p| alive(p)) {
                        return Err(RunDirError::Locked {
                            dir: dir.display().to_string(),
                            pid,
                            lock: path.display().to_string(),
                        });
                    }
                    eprintln!(
                        "notice: {} was left by a process that is no longer running ({}); taking it over",
                        path.display(),
                        holder.map_or("no pid".into(), |p| format!("pid {p}"))
                    );
                    std::fs::remove_file(&path).map_err(io_error(&path))?;
                }
                Err(e) => return Err(io_error(&path)(e)),
            }
        }
        Err(RunDirError::Io {
            path: path.display().to_string(),
            message: "another process took the lock at the same moment".into(),
        })
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

/// Whether process `pid` is running (signal 0 probes without sending anything).
fn alive(pid: u32) -> bool {
    let Ok(pid) = libc::pid_t::try_from(pid) else {
        return false;
    };
    if pid <= 0 {
        return false;
    }
    // SAFETY: kill with signal 0 only checks that the process exists and may be signalled.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() == Some(libc::EPERM)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("aprr-lock-{name}-"))
            .tempdir()
            .unwrap()
    }

    #[test]
    fn a_second_holder_is_refused_and_the_lock_is_released_on_drop() {
        let scratch = dir("second");
        let d = scratch.path();
        let lock = RunLock::acquire(d).unwrap();
        let e = RunLock::acquire(d).unwrap_err().to_string();
        assert!(
            e.contains(&format!("process {}", std::process::id())),
            "{e}"
        );
        drop(lock);
        assert!(!d.join(LOCK_FILE).exists());
        RunLock::acquire(d).unwrap();
    }

    #[test]
    fn a_stale_lock_of_a_dead_process_is_taken_over() {
        let scratch = dir("stale");
        let d = scratch.path();
        // A child that has exited: its pid is free (or reused by a process we cannot see: rare).
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let pid = child.id();
        child.wait().unwrap();
        std::fs::write(d.join(LOCK_FILE), format!("{pid}\n")).unwrap();
        let _lock = RunLock::acquire(d).unwrap();
        let text = std::fs::read_to_string(d.join(LOCK_FILE)).unwrap();
        assert_eq!(text.trim(), std::process::id().to_string());
        std::fs::write(d.join("x"), "").unwrap();
    }
}

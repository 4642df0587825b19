//! A process killed with SIGKILL while rewriting a file with `atomic_write` leaves the file whole:
//! either an old version or the new one, never a part (or 0 bytes). The test runs itself as the
//! child: with `APRR_ATOMIC_CHILD` set it rewrites the file in a loop until killed.

use aprr_run_dir::atomic_write;
use std::path::PathBuf;
use std::time::Duration;

/// A large version `k` of the file: every byte says which version it is.
fn version(k: u8) -> Vec<u8> {
    vec![b'a' + k % 26; 8 << 20]
}

#[test]
fn child_rewrites_until_killed() {
    let Ok(path) = std::env::var("APRR_ATOMIC_CHILD") else {
        return; // Only the child runs this.
    };
    let path = PathBuf::from(path);
    for k in 1.. {
        atomic_write(&path, &version(k)).unwrap();
    }
}

#[test]
fn a_rewrite_killed_with_sigkill_leaves_a_whole_file() {
    let scratch = tempfile::tempdir().unwrap();
    let path = scratch.path().join("episodes.jsonl");
    for round in 0..5u64 {
        atomic_write(&path, &version(0)).unwrap();
        let mut child = std::process::Command::new(std::env::current_exe().unwrap())
            .args(["--exact", "child_rewrites_until_killed", "--nocapture"])
            .env("APRR_ATOMIC_CHILD", &path)
            .spawn()
            .unwrap();
        // Kill at a different moment of the write each round.
        std::thread::sleep(Duration::from_millis(150 + 37 * round));
        child.kill().unwrap(); // SIGKILL on unix
        child.wait().unwrap();
        let bytes = std::fs::read(&path).unwrap();
        assert_eq!(bytes.len(), 8 << 20, "round {round}: a partial file");
        assert!(
            bytes.iter().all(|&b| b == bytes[0]),
            "round {round}: mixed versions"
        );
    }
}

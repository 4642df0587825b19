//! Running the `aprr` binary from the CLI's integration tests, and their scratch folders.
#![allow(dead_code)] // each test file uses a part

use std::path::PathBuf;
use std::process::Command;

/// Runs `aprr args`; returns whether it succeeded and its stderr followed by its stdout. A panic
/// fails the test whatever the exit status.
pub fn aprr(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_aprr"))
        .args(args)
        .output()
        .expect("run aprr");
    let text =
        String::from_utf8_lossy(&out.stderr).to_string() + &String::from_utf8_lossy(&out.stdout);
    assert!(!text.contains("panicked"), "aprr {args:?} panicked: {text}");
    (out.status.success(), text)
}

/// Folder `name`, not yet made, inside a scratch folder that is removed when the returned guard
/// drops.
pub fn scratch(name: &str) -> (tempfile::TempDir, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let d = root.path().join(name);
    (root, d)
}

//! Running the `aprr` binary from the CLI's integration tests.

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

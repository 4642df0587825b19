//! Content hashes (SHA-256, hex) that identify configs and checkpoints in a run's manifest.

use crate::error::{RunDirResult, io_error};
use sha2::{Digest, Sha256};
use std::path::Path;

/// The SHA-256 of `bytes`, as 64 hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The SHA-256 of the file at `path`, as 64 hex digits.
pub fn sha256_file(path: &Path) -> RunDirResult<String> {
    let bytes = std::fs::read(path).map_err(io_error(path))?;
    Ok(sha256_hex(&bytes))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_of_abc_is_the_standard_one() {
        assert_eq!(
            sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}

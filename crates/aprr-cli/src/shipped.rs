//! Files the project ships (the RL* weights, the default train config), found wherever `aprr` is
//! run from: the working directory first, then beside the binary (`target/release/aprr` sits two
//! folders below the repository), then the repository the binary was built from.

use anyhow::{Result, bail};
use std::path::{Path, PathBuf};

/// The shipped file `rel` (a path relative to the repository root), or an error listing every
/// place tried.
pub fn shipped_file(rel: &str) -> Result<PathBuf> {
    let mut tried = vec![PathBuf::from(rel)];
    let exe = std::env::current_exe().ok();
    if let Some(dir) = exe.as_deref().and_then(Path::parent) {
        tried.push(dir.join("../..").join(rel));
        tried.push(dir.join(rel));
    }
    tried.push(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(rel),
    );
    if let Some(found) = tried.iter().find(|p| p.is_file()) {
        return Ok(found.clone());
    }
    let list: Vec<String> = tried.iter().map(|p| p.display().to_string()).collect();
    bail!(
        "the shipped file {rel} was not found; tried {}",
        list.join(", ")
    )
}

//! Starting a run over without deleting the old one.

use crate::error::{RunDirResult, io_error};
use std::path::{Path, PathBuf};

/// Moves every entry of `dir` whose name is in `names` into a new `dir/previous-N/` (the first
/// free N) and returns that folder, or `None` when none of them is there.
pub fn move_aside(dir: &Path, names: &[&str]) -> RunDirResult<Option<PathBuf>> {
    let present: Vec<&str> = names
        .iter()
        .copied()
        .filter(|n| dir.join(n).exists())
        .collect();
    if present.is_empty() {
        return Ok(None);
    }
    let aside = (1..)
        .map(|k| dir.join(format!("previous-{k}")))
        .find(|p| !p.exists())
        .expect("a free name");
    std::fs::create_dir(&aside).map_err(io_error(&aside))?;
    for n in present {
        let to = aside.join(n);
        std::fs::rename(dir.join(n), &to).map_err(io_error(&to))?;
    }
    Ok(Some(aside))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moves_the_named_files_into_a_fresh_folder() {
        let scratch = tempfile::tempdir().unwrap();
        let dir = scratch.path();
        std::fs::write(dir.join("a"), "1").unwrap();
        std::fs::write(dir.join("keep"), "2").unwrap();
        assert_eq!(
            move_aside(dir, &["a", "b"]).unwrap(),
            Some(dir.join("previous-1"))
        );
        assert_eq!(
            std::fs::read_to_string(dir.join("previous-1/a")).unwrap(),
            "1"
        );
        assert!(dir.join("keep").exists() && !dir.join("a").exists());
        std::fs::write(dir.join("a"), "3").unwrap();
        assert_eq!(
            move_aside(dir, &["a"]).unwrap(),
            Some(dir.join("previous-2"))
        );
        assert_eq!(move_aside(dir, &["a"]).unwrap(), None);
    }
}

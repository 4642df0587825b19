//! A TOML file with an optional `base` chain, merged into one table.

use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// The key that names a file's base.
pub const BASE_KEY: &str = "base";

/// The longest chain of bases followed (a longer one is almost surely a mistake).
const MAX_DEPTH: usize = 16;

/// What went wrong reading a config file, naming the file at fault (in a chain of bases, the
/// one that could not be read or that holds the mistake).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ConfigFileError {
    /// The file could not be read.
    #[error("{path}: {message}")]
    Read {
        /// The file.
        path: String,
        /// The OS message.
        message: String,
    },
    /// The file is not valid TOML, its `base` chain is bad, or a value does not fit the config.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

impl ConfigFileError {
    fn new(path: &Path, message: impl Into<String>) -> Self {
        Self::Invalid {
            path: path.display().to_string(),
            message: message.into(),
        }
    }

    /// The file at fault.
    pub fn path(&self) -> &str {
        match self {
            Self::Read { path, .. } | Self::Invalid { path, .. } => path,
        }
    }

    /// What is wrong, without the file.
    pub fn message(&self) -> &str {
        match self {
            Self::Read { message, .. } | Self::Invalid { message, .. } => message,
        }
    }
}

/// Reads `path` and the chain of files it names as `base`, and merges them (each file over its
/// base). The result holds no `base` key.
pub fn read_merged_table(path: &Path) -> Result<toml::Table, ConfigFileError> {
    let mut chain: Vec<PathBuf> = Vec::new();
    read_chain(path, &mut chain)
}

/// Reads `path` with its bases (see [`read_merged_table`]) into `T`; unknown fields and type
/// errors name the file given.
pub fn load_toml<T: DeserializeOwned>(path: &Path) -> Result<T, ConfigFileError> {
    let table = read_merged_table(path)?;
    T::deserialize(table).map_err(|e| ConfigFileError::new(path, e.to_string()))
}

fn read_chain(path: &Path, chain: &mut Vec<PathBuf>) -> Result<toml::Table, ConfigFileError> {
    let identity = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    if chain.contains(&identity) {
        return Err(ConfigFileError::new(
            path,
            "its chain of `base` files loops",
        ));
    }
    if chain.len() >= MAX_DEPTH {
        return Err(ConfigFileError::new(
            path,
            format!("more than {MAX_DEPTH} `base` files in a chain"),
        ));
    }
    chain.push(identity);
    let text = std::fs::read_to_string(path).map_err(|e| ConfigFileError::Read {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| ConfigFileError::new(path, e.to_string()))?;
    let Some(base) = table.remove(BASE_KEY) else {
        return Ok(table);
    };
    let Some(base) = base.as_str() else {
        return Err(ConfigFileError::new(
            path,
            format!("`{BASE_KEY}` must be a file name (a string), found {base}"),
        ));
    };
    let base_path = path.parent().unwrap_or(Path::new("")).join(base);
    let mut merged = read_chain(&base_path, chain)?;
    merge_into(&mut merged, table);
    Ok(merged)
}

/// Merges `overlay` onto `base`: tables key by key, any other value replacing the base's.
fn merge_into(base: &mut toml::Table, overlay: toml::Table) {
    for (key, value) in overlay {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_into(b, o),
            (_, value) => {
                base.insert(key, value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    fn temp_dir(name: &str) -> tempfile::TempDir {
        tempfile::Builder::new()
            .prefix(&format!("aprr-config-{name}-"))
            .tempdir()
            .unwrap()
    }

    #[test]
    fn an_overlay_changes_only_what_it_names() {
        let d_scratch = temp_dir("overlay");
        let d = d_scratch.path();
        write(d, "base.toml", "a = 1\nb = 2\n[net]\nx = 1\ny = [1, 2]\n");
        let top = write(
            d,
            "top.toml",
            "base = \"base.toml\"\nb = 3\n[net]\ny = [5]\n",
        );
        let t = read_merged_table(&top).unwrap();
        let expected: toml::Table =
            toml::from_str("a = 1\nb = 3\n[net]\nx = 1\ny = [5]\n").unwrap();
        assert_eq!(t, expected);
    }

    #[test]
    fn bases_chain_and_resolve_beside_the_file() {
        let d_scratch = temp_dir("chain");
        let d = d_scratch.path();
        std::fs::create_dir_all(d.join("experiments")).unwrap();
        write(d, "root.toml", "a = 1\nb = 1\nc = 1\n");
        write(d, "mid.toml", "base = \"root.toml\"\nb = 2\n");
        let top = write(d, "experiments/top.toml", "base = \"../mid.toml\"\nc = 3\n");
        let t = read_merged_table(&top).unwrap();
        let expected: toml::Table = toml::from_str("a = 1\nb = 2\nc = 3\n").unwrap();
        assert_eq!(t, expected);
    }

    #[test]
    fn a_loop_a_missing_base_and_a_bad_base_are_clear_errors() {
        let d_scratch = temp_dir("errors");
        let d = d_scratch.path();
        let a = write(d, "a.toml", "base = \"b.toml\"\n");
        write(d, "b.toml", "base = \"a.toml\"\n");
        let e = read_merged_table(&a).unwrap_err();
        assert!(e.message().contains("loops"), "{e}");
        let m = write(d, "m.toml", "base = \"nowhere.toml\"\n");
        let e = read_merged_table(&m).unwrap_err();
        assert!(e.path().ends_with("nowhere.toml"), "{e}");
        let n = write(d, "n.toml", "base = 3\n");
        let e = read_merged_table(&n).unwrap_err();
        assert!(e.message().contains("must be a file name"), "{e}");
    }

    #[test]
    fn unknown_fields_name_the_file() {
        #[derive(serde::Deserialize, Debug)]
        #[serde(deny_unknown_fields)]
        #[allow(dead_code)]
        struct C {
            a: i64,
        }
        let d_scratch = temp_dir("unknown");
        let d = d_scratch.path();
        write(d, "base.toml", "a = 1\n");
        let top = write(d, "top.toml", "base = \"base.toml\"\nz = 1\n");
        let e = load_toml::<C>(&top).unwrap_err();
        assert!(
            e.path().ends_with("top.toml") && e.message().contains("z"),
            "{e}"
        );
        assert_eq!(load_toml::<C>(&d.join("base.toml")).unwrap().a, 1);
    }
}

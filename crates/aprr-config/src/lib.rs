//! Reading aprr's TOML configuration files. A file may name a base file (`base = "rl_star.toml"`,
//! relative to the file's own folder) and hold only what it changes: its tables are merged onto
//! the base's, key by key, a nested table merged the same way and any other value replacing the
//! base's. The merged table is then deserialised into the crate's config struct, whose own
//! `deny_unknown_fields` and `validate` do the checking, the latter with the range checks of
//! `range_check.rs` (the field, the value and the allowed range in every error).

mod config_file;
mod range_check;

pub use config_file::{BASE_KEY, ConfigFileError, load_toml, read_merged_table};
pub use range_check::{RangeError, check_count, check_f32, check_f64, check_positive};

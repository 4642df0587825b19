//! Benchmark splits.

use std::fmt;
use std::str::FromStr;

/// A benchmark split (TASK.md section 3): `train` has 38 homes and samples episodes on demand;
/// `val` has 12 unseen homes and a fixed set of 400 episodes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum Split {
    /// 38 training homes.
    Train,
    /// 12 unseen validation homes.
    Val,
}

impl Split {
    /// The split's name as written in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Split::Train => "train",
            Split::Val => "val",
        }
    }
}

/// An unknown split name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ParseSplitError(pub String);

impl fmt::Display for ParseSplitError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown split `{}`: expected `train` or `val`", self.0)
    }
}

impl std::error::Error for ParseSplitError {}

impl FromStr for Split {
    type Err = ParseSplitError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "train" => Ok(Split::Train),
            "val" => Ok(Split::Val),
            _ => Err(ParseSplitError(s.to_string())),
        }
    }
}

impl fmt::Display for Split {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

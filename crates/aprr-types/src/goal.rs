//! The episode goal: "find `object` on `start_receptacle`" (OVMM; the goal receptacle is where a later
//! place skill would put it, and is part of the instruction the agent receives).

use crate::{ObjectCategory, ReceptacleCategory};
use std::fmt;

/// What the agent is asked to find. This is the only goal information an agent receives.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Goal {
    /// The small object to find, e.g. `cup`.
    pub object: ObjectCategory,
    /// The receptacle category the object lies on, e.g. `table`.
    pub start_receptacle: ReceptacleCategory,
    /// The receptacle category the object would be placed on afterwards (OVMM instruction).
    pub goal_receptacle: ReceptacleCategory,
}

impl fmt::Display for Goal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} on {} (then to {})",
            self.object, self.start_receptacle, self.goal_receptacle
        )
    }
}

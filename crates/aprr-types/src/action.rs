//! The discrete action space of OVMM ObjectNav (TASK.md section 1).

use std::fmt;
use std::str::FromStr;

/// One discrete action. MOVE_FORWARD moves 0.25 m; the turns rotate by the configured angle
/// (30 deg in exploration, 15 deg in the last mile); STOP ends the episode (or the phase).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Action {
    /// End the episode (or hand over from exploration to the last mile).
    Stop,
    /// Move forward by the configured step (0.25 m, OVMM).
    MoveForward,
    /// Rotate counter-clockwise by the configured turn angle.
    TurnLeft,
    /// Rotate clockwise by the configured turn angle.
    TurnRight,
}

impl Action {
    /// All actions in their index order (the order of policy logits).
    pub const ALL: [Action; 4] = [
        Action::Stop,
        Action::MoveForward,
        Action::TurnLeft,
        Action::TurnRight,
    ];

    /// Index of the action in [`Action::ALL`] (0..4).
    pub fn index(self) -> usize {
        self as usize
    }

    /// The action with index `i`, or `None` when `i >= 4`.
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }

    /// The habitat-style name, e.g. `MOVE_FORWARD`.
    pub fn name(self) -> &'static str {
        match self {
            Action::Stop => "STOP",
            Action::MoveForward => "MOVE_FORWARD",
            Action::TurnLeft => "TURN_LEFT",
            Action::TurnRight => "TURN_RIGHT",
        }
    }
}

impl fmt::Display for Action {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Action {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Action::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s))
            .ok_or_else(|| {
                format!(
                    "unknown action `{s}`: expected STOP, MOVE_FORWARD, TURN_LEFT or TURN_RIGHT"
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_round_trips_and_names_parse() {
        for a in Action::ALL {
            assert_eq!(Action::from_index(a.index()), Some(a));
            assert_eq!(a.name().parse::<Action>(), Ok(a));
        }
        assert_eq!(Action::from_index(4), None);
        assert!("JUMP".parse::<Action>().is_err());
    }
}

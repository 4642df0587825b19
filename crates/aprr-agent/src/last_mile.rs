//! The last mile (paper Sec. 3.5; TASK.md sections 1 and 6): after the exploration agent's STOP,
//! a last-mile agent takes over the same episode (same step budget, the exploration agent's map)
//! and the episode ends at its STOP. Turns in the last mile are `turn_deg` (alpha, 15 deg in the
//! paper, 30 in its ablation); the evaluator sets the simulator's turn angle at the hand-over.

use crate::agent::Agent;
use aprr_map::SemanticMap;
use serde::{Deserialize, Serialize};

/// Which last mile follows the exploration agent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum LastMileKind {
    /// None: the exploration agent's STOP ends the episode (the behaviour without a last mile).
    #[default]
    None,
    /// The learned last-mile policy (paper Sec. 3.5; a checkpoint).
    Learned,
    /// Ours, non-learned: turn and step towards where the detector is most confident, then stop.
    GreedyConfidence,
}

impl LastMileKind {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            LastMileKind::None => "none",
            LastMileKind::Learned => "learned",
            LastMileKind::GreedyConfidence => "greedy-confidence",
        }
    }
}

/// A last-mile agent: an [`Agent`] that is told when it takes over.
pub trait LastMile: Agent {
    /// Takes over from the exploration agent, whose map (when it keeps one) is `map`; `turn_deg`
    /// is the turn angle from now on.
    fn take_over(&mut self, map: Option<&SemanticMap>, turn_deg: f32);
}

/// When the exploration agent hands over to the last mile.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum HandOver {
    /// At the exploration agent's STOP (after its own final approach).
    #[default]
    Stop,
    /// As soon as the exploration agent has confirmed the target within
    /// `confirm_distance_m` (before its final approach; the paper's "replaces the original
    /// last-mile modules"), or at its STOP if that comes first.
    Confirmed,
}

/// Parameters of the last mile shared by every kind (`[last_mile]` of an eval).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LastMileConfig {
    /// Turn angle in the last mile, degrees (alpha: 15, the paper's best; 30 in its ablation).
    pub turn_deg: f32,
    /// Steps the last mile may take; at the last one the evaluator stops the robot where it is
    /// (the episode's 800 still holds) (ours: 100, the training budget).
    pub max_steps: u32,
    /// When the exploration agent hands over (`stop`).
    pub hand_over: HandOver,
    /// With `hand_over = confirmed`: the distance to the confirmed target at which the last
    /// mile takes over, m (2.0).
    pub confirm_distance_m: f32,
}

impl Default for LastMileConfig {
    fn default() -> Self {
        Self {
            turn_deg: 15.0,
            max_steps: 100,
            hand_over: HandOver::Stop,
            confirm_distance_m: 2.0,
        }
    }
}

impl LastMileConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), aprr_config::RangeError> {
        aprr_config::check_f32("last_mile.turn_deg", self.turn_deg, 1.0, 180.0)?;
        aprr_config::check_count("last_mile.max_steps", self.max_steps, 1, 800)?;
        aprr_config::check_f32(
            "last_mile.confirm_distance_m",
            self.confirm_distance_m,
            0.1,
            20.0,
        )
    }
}

//! The agent trait.

use aprr_map::SemanticMap;
use aprr_perception::Detections;
use aprr_types::{Action, Goal, Observation};
use std::str::FromStr;

/// What an agent perceives at one step.
#[derive(Clone, Copy, Debug)]
pub struct Percept<'a> {
    /// The observation (RGB, depth, GPS, compass, goal).
    pub observation: &'a Observation,
    /// The perception module's detections of the goal vocabulary in this frame.
    pub detections: &'a Detections,
}

/// An agent: `reset(goal)` at the start of an episode, then `act(percept)` every step.
pub trait Agent: Send {
    /// Starts an episode with `goal`.
    fn reset(&mut self, goal: Goal);

    /// The next action.
    fn act(&mut self, percept: &Percept<'_>) -> Action;

    /// Tells the agent that `action`, not the one its last `act` returned, was executed (when
    /// another agent drives and this one labels or advises: DAgger's expert, APRR's rule model),
    /// so its bookkeeping (collision marking, stuck detection) follows what really happened.
    fn executed(&mut self, action: Action) {
        let _ = action;
    }

    /// The agent's last decision as a distribution over [`Action::ALL`] (STOP, MOVE_FORWARD,
    /// TURN_LEFT, TURN_RIGHT), when it can serve as a rule model (APRR's A_rule, Eq. 5).
    fn action_distribution(&self) -> Option<[f32; 4]> {
        None
    }

    /// The agent's semantic map, when it keeps one (for pictures of what it knew).
    fn semantic_map(&self) -> Option<&SemanticMap> {
        None
    }

    /// The distance (m) from the agent to the nearest target it has confirmed (Rule*: the target
    /// object seen on a start receptacle in enough frames), when it has one and keeps track of
    /// such a thing (the last mile's early hand-over).
    fn confirmed_target_distance(&self) -> Option<f32> {
        None
    }

    /// APRR: the episode's mean lambda and the share of its steps whose executed action differs
    /// from the Rule Model's choice (recorded per episode by the evaluator).
    fn mixture(&self) -> Option<(f32, f32)> {
        None
    }

    /// APRR: lambda at every step of the episode so far (for pictures).
    fn lambda_trace(&self) -> Option<&[f32]> {
        None
    }

    /// Why the agent stopped, when it decided to (e.g. `no_frontier`), for the evaluator's log.
    fn stop_reason(&self) -> Option<&'static str> {
        None
    }

    /// An error the agent met in its last `act` (an agent written in another language, whose
    /// call can fail), taken: the evaluator ends the episode with it instead of recording it.
    fn take_failure(&mut self) -> Option<String> {
        None
    }
}

/// The non-learned agents by name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
pub enum AgentKind {
    /// Frontier-based exploration.
    Fbe,
    /// PoLo (ours, after Wang & Soh 2024): FBE with frontiers ranked by an object-location prior.
    Polo,
    /// Rule*, the refined home-robot heuristic.
    Rule,
    /// RL*, the end-to-end PPO policy (a trained checkpoint, in `aprr-policy`).
    Rl,
    /// APRR's exploration: a learned policy and Rule* mixed by the Decision Net (a trained
    /// checkpoint, in `aprr-policy`).
    Aprr,
}

impl AgentKind {
    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            AgentKind::Fbe => "fbe",
            AgentKind::Polo => "polo",
            AgentKind::Rule => "rule",
            AgentKind::Rl => "rl",
            AgentKind::Aprr => "aprr",
        }
    }
}

impl FromStr for AgentKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "fbe" => Ok(AgentKind::Fbe),
            "polo" => Ok(AgentKind::Polo),
            "rule" => Ok(AgentKind::Rule),
            "rl" => Ok(AgentKind::Rl),
            "aprr" => Ok(AgentKind::Aprr),
            _ => Err(format!(
                "unknown agent `{s}`: expected `fbe`, `polo`, `rule`, `rl` or `aprr`"
            )),
        }
    }
}

//! Agents (TASK.md section 6): everything that turns what the robot perceives into an action, behind
//! one [`Agent`] trait. An agent sees a [`Percept`] (the observation and its perception's
//! detections) and nothing else: this crate depends on neither the simulator nor ground truth.

mod agent;
mod fbe;
mod goal_cells;
mod greedy_last_mile;
mod last_mile;
mod polo_frontier;
mod polo_prior;
mod rule_agent;
mod stop_rule;

pub use agent::{Agent, AgentKind, Percept};
pub use fbe::{FbeAgent, fbe_agent};
pub use goal_cells::{object_on_start_receptacle, start_receptacles_not_close};
pub use greedy_last_mile::{GreedyConfig, GreedyLastMile};
pub use last_mile::{HandOver, LastMile, LastMileConfig, LastMileKind};
pub use polo_frontier::{ClusterScore, PoloConfig, PoloRanker};
pub use polo_prior::{GoalPrior, POLO_PRIOR_VERSION, PoloPrior};
pub use rule_agent::{RuleAgent, RuleConfig};
pub use stop_rule::heading_error_to;

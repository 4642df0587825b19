//! FBE, frontier-based exploration (Yamauchi 1998; the paper's baseline): the nearest frontier
//! until the target is seen on a start receptacle, then to it and stop. It is Rule* without the
//! panorama, the receptacle visits and the blacklist ([`RuleConfig::fbe`]).

use crate::rule_agent::{RuleAgent, RuleConfig};

/// The FBE agent.
pub type FbeAgent = RuleAgent;

/// An FBE agent with the default map and planner.
pub fn fbe_agent() -> Result<FbeAgent, aprr_map::MapError> {
    RuleAgent::new(RuleConfig::fbe())
}

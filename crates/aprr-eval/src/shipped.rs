//! The shipped model files, relative to the repository root: the defaults of `EvalConfig` and the
//! weights the rows of `aprr reproduce` name.

use aprr_agent::AgentKind;
use std::path::PathBuf;

/// APRR's exploration model.
pub const APRR_EXPLORE: &str = "models/aprr_explore.safetensors";
/// RL*.
pub const RL_STAR: &str = "models/rl_star.safetensors";
/// The learned last mile, alpha 15 deg.
pub const LAST_MILE: &str = "models/last_mile.safetensors";
/// The learned last mile, alpha 30 deg.
pub const LAST_MILE_ALPHA30: &str = "models/last_mile_alpha30.safetensors";
/// PoLo's object-location prior (`aprr polo-prior`).
pub const POLO_PRIOR: &str = "models/polo_prior.json";

/// The shipped checkpoint of `agent`: APRR's exploration model for `AgentKind::Aprr`, RL* for
/// every other kind (Rule* and FBE do not read it).
pub fn shipped_checkpoint(agent: AgentKind) -> PathBuf {
    PathBuf::from(match agent {
        AgentKind::Aprr => APRR_EXPLORE,
        _ => RL_STAR,
    })
}

//! Evaluation (SPEC sections 2 and 8): runs an agent with a perception mode over an episode set,
//! in parallel, resumably, and reports the paper's metrics. Ground truth enters here, and only
//! here and in the detector's input: metrics read the simulator's privileged information.

mod episode_result;
mod error;
mod evaluation;
mod metrics;
mod perception_factory;
mod report;
mod run_episode;
mod viz;

pub use episode_result::EpisodeResult;
pub use error::{EvalError, EvalResult};
pub use evaluation::{EvalConfig, evaluate, read_results};
pub use metrics::{EpisodeMetrics, spl};
pub use perception_factory::{PerceptionConfig, make_detector};
pub use report::{Summary, markdown_table, summarize};
pub use run_episode::perception_seed;
pub use run_episode::{Trajectory, run_episode};
pub use viz::save_rgb;

//! Evaluation (TASK.md sections 2 and 8): runs an agent with a perception mode over an episode set,
//! in parallel, resumably, and reports the paper's metrics. Ground truth enters here, and only
//! here and in the detector's input: metrics read the simulator's privileged information.

mod driver_comparison;
mod episode_progress;
mod episode_result;
mod error;
mod evaluation;
mod metrics;
mod paired;
mod replicates;
mod report;
mod run_episode;
mod run_manifest;
mod shared_evaluation;
mod shipped;
mod viz;

pub use aprr_sim_perception::{PerceptionConfig, make_perception};
pub use driver_comparison::{
    BranchGroup, BranchPoint, ComparisonConfig, Outcome, StretchDriver, branch_groups,
    compare_drivers, read_branch_points, summary_table, write_branch_points,
};
pub use episode_result::{EpisodeResult, ExplorationStop, MixtureStats};
pub use error::{EvalError, EvalResult};
pub use evaluation::{EvalConfig, ExternalAgent, evaluate, read_results};
pub use metrics::{EpisodeMetrics, spl};
pub use paired::{
    BOOTSTRAP_RESAMPLES, McNemar, MeanInterval, PairedDifference, bootstrap_mean, match_episodes,
    mcnemar, paired_bootstrap, percentile,
};
pub use replicates::{ReplicateSpread, match_replicates, replicate_spread};
pub use report::{Summary, markdown_table, summarize};
pub use run_episode::perception_seed;
pub use run_episode::{
    LastMileRun, Trajectory, run_episode, run_episode_branches, run_episode_observed,
};
pub use run_manifest::{RUN_MANIFEST_VERSION, RunManifest};
pub use shared_evaluation::evaluate_shared;
pub use shipped::{
    APRR_EXPLORE, LAST_MILE, LAST_MILE_ALPHA30, POLO_PRIOR, RL_STAR, shipped_checkpoint,
};
pub use viz::save_rgb;

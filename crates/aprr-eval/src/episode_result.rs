//! One line of `episodes.jsonl`.

use crate::metrics::EpisodeMetrics;
use serde::{Deserialize, Serialize};

/// The record of one finished episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// Episode id.
    pub episode: u32,
    /// Home index.
    pub home: u32,
    /// The instruction, e.g. "cup on table (then to sink)".
    pub goal: String,
    /// SR, oriented SR, DTG, DTG-geo, PIC and SPL (TASK.md section 2), as top-level JSON fields.
    #[serde(flatten)]
    pub metrics: EpisodeMetrics,
    /// Steps taken.
    pub steps: u32,
    /// Rejected moves.
    pub collisions: u32,
    /// Path travelled (m).
    pub path_length_m: f32,
    /// Geodesic distance from the start to the nearest viewpoint (m).
    pub shortest_path_m: f32,
    /// Largest fraction of the final frame covered by one candidate's ground-truth mask, wherever
    /// the agent stood (a diagnostic: with `dtg_geo` it tells a stop at the wrong place from a
    /// stop at the right place looking the wrong way). 0 in records written before it existed.
    #[serde(default)]
    pub final_coverage: f32,
    /// The first step after which a STOP would have succeeded (`None`: never), whatever the
    /// agent did then: with `success` it tells an agent that never got there from one that got
    /// there and did not stop. Absent in records written before it existed.
    #[serde(default)]
    pub first_stoppable_step: Option<u32>,
    /// Why it ended: `stop:<agent's reason>`, `stop:last_mile:<its reason>` or `max_steps`.
    pub end_reason: String,
    /// Where the exploration agent called STOP and handed over to the last mile (absent without
    /// a last mile, and when the episode hit the step limit before any STOP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub exploration_stop: Option<ExplorationStop>,
    /// APRR's mixture over the exploration (absent for the other agents).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mixture: Option<MixtureStats>,
    /// Wall time of the episode (s); the only field that differs between identical runs.
    pub wall_s: f64,
}

/// APRR's Decision Net over one episode's exploration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MixtureStats {
    /// Mean lambda (the weight of the learned policy in A_final, Eq. 5).
    pub mean_lambda: f32,
    /// Share of the steps whose executed action differs from the Rule Model's choice.
    pub overrule_share: f32,
}

/// The exploration agent's STOP that handed over to the last mile.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExplorationStop {
    /// Steps taken before it (the last mile's steps follow).
    pub step: u32,
    /// The pose there `[x, y, yaw]` (world, m and rad).
    pub pose: [f32; 3],
    /// Whether a STOP there would already have succeeded.
    pub success_if_stopped: bool,
    /// And with the orientation criterion too.
    pub oriented_if_stopped: bool,
    /// It handed over on confirming the target nearby, before its own STOP
    /// (`last_mile.hand_over = confirmed`); false at its STOP.
    #[serde(default)]
    pub confirmed: bool,
}

impl ExplorationStop {
    /// The hand-over after `step` steps at `pose`, `latest` being the simulator's state there;
    /// `confirmed` when it came before the exploration agent's STOP.
    pub fn at(
        step: u32,
        pose: aprr_types::Pose2,
        latest: Option<&aprr_sim::Privileged>,
        confirmed: bool,
    ) -> Self {
        Self {
            step,
            pose: [pose.x, pose.y, pose.yaw],
            success_if_stopped: latest.is_some_and(|p| p.success_if_stopped),
            oriented_if_stopped: latest.is_some_and(|p| p.oriented_if_stopped),
            confirmed,
        }
    }
}

impl EpisodeResult {
    /// The record with its wall time zeroed (for comparing runs).
    pub fn without_time(&self) -> Self {
        Self {
            wall_s: 0.0,
            ..self.clone()
        }
    }
}

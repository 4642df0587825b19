//! Per-episode metrics exactly as TASK.md section 2.

use aprr_sim::{EndReason, EpisodeConfig, Privileged};
use serde::{Deserialize, Serialize};

/// The metrics of one finished episode.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// STOP called, within `success_distance_m` (0.1 m) of a viewpoint, target covering at least
    /// `success_min_coverage` (0.001) of the final frame.
    pub success: bool,
    /// Success and facing within 15 deg of that viewpoint's yaw (paper Eq. 9).
    pub oriented_success: bool,
    /// Euclidean floor-plane distance from the final position to the nearest candidate's centre (m).
    pub dtg: f32,
    /// Geodesic distance from the final position to the nearest viewpoint (m; habitat's DistanceToGoal).
    pub dtg_geo: f32,
    /// Fraction of the final frame covered by the target's mask; 0 unless within the success
    /// distance of a viewpoint (habitat's pick_goal_iou_coverage).
    pub pic: f32,
    /// Success weighted by shortest path over path taken.
    pub spl: f32,
}

/// SPL of one episode: `success * shortest / max(shortest, taken)` (Anderson et al. 2018).
pub fn spl(success: bool, shortest_m: f32, taken_m: f32) -> f32 {
    if !success {
        return 0.0;
    }
    let denom = shortest_m.max(taken_m);
    if denom <= 0.0 {
        1.0
    } else {
        shortest_m / denom
    }
}

impl EpisodeMetrics {
    /// The metrics from the final privileged information, the start's geodesic distance to the
    /// nearest viewpoint and the path the agent travelled (m).
    pub fn from_final(
        last: &Privileged,
        shortest_m: f32,
        taken_m: f32,
        config: &EpisodeConfig,
    ) -> Self {
        let at_viewpoint = last.euclidean_to_viewpoint < config.success_distance_m;
        let stopped = last.end == Some(EndReason::Stop);
        let success =
            stopped && at_viewpoint && last.target_coverage >= config.success_min_coverage;
        let oriented_success =
            success && last.viewpoint_yaw_error < config.oriented_success_deg.to_radians();
        Self {
            success,
            oriented_success,
            dtg: last.distance_to_candidate,
            dtg_geo: last.geodesic_to_viewpoint,
            pic: if at_viewpoint {
                last.target_coverage
            } else {
                0.0
            },
            spl: spl(success, shortest_m, taken_m),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_types::Pose2;

    fn final_state(
        euclid: f32,
        coverage: f32,
        yaw_err_deg: f32,
        end: Option<EndReason>,
    ) -> Privileged {
        Privileged {
            pose: Pose2::default(),
            collided: false,
            collisions: 0,
            geodesic_to_viewpoint: euclid + 0.01,
            euclidean_to_viewpoint: euclid,
            viewpoint_yaw_error: yaw_err_deg.to_radians(),
            distance_to_candidate: 0.8,
            target_coverage: coverage,
            success_if_stopped: false,
            oriented_if_stopped: false,
            steps: 40,
            end,
        }
    }

    #[test]
    fn success_needs_stop_distance_and_coverage() {
        let c = EpisodeConfig::default();
        let stop = Some(EndReason::Stop);
        assert!(
            EpisodeMetrics::from_final(&final_state(0.05, 0.01, 5.0, stop), 5.0, 6.0, &c).success
        );
        assert!(
            !EpisodeMetrics::from_final(
                &final_state(0.05, 0.01, 5.0, Some(EndReason::MaxSteps)),
                5.0,
                6.0,
                &c
            )
            .success,
            "no STOP"
        );
        assert!(
            !EpisodeMetrics::from_final(&final_state(0.15, 0.01, 5.0, stop), 5.0, 6.0, &c).success,
            "too far"
        );
        assert!(
            !EpisodeMetrics::from_final(&final_state(0.05, 0.0005, 5.0, stop), 5.0, 6.0, &c)
                .success,
            "target not in view"
        );
        let m = EpisodeMetrics::from_final(&final_state(0.05, 0.01, 20.0, stop), 5.0, 6.0, &c);
        assert!(
            m.success && !m.oriented_success,
            "facing 20 deg off: success, not oriented"
        );
    }

    #[test]
    fn spl_pic_and_dtg_on_hand_made_episodes() {
        let c = EpisodeConfig::default();
        let stop = Some(EndReason::Stop);
        let m = EpisodeMetrics::from_final(&final_state(0.05, 0.02, 5.0, stop), 5.0, 8.0, &c);
        assert!((m.spl - 5.0 / 8.0).abs() < 1e-6);
        assert_eq!(
            spl(true, 5.0, 4.0),
            1.0,
            "a path shorter than the grid's shortest counts as optimal"
        );
        assert_eq!(spl(false, 5.0, 5.0), 0.0);
        assert!((m.pic - 0.02).abs() < 1e-7);
        let far = EpisodeMetrics::from_final(&final_state(0.4, 0.02, 5.0, stop), 5.0, 8.0, &c);
        assert_eq!(far.pic, 0.0, "PIC is zero away from viewpoints");
        assert_eq!(far.dtg, 0.8);
        assert!((far.dtg_geo - 0.41).abs() < 1e-6);
    }
}

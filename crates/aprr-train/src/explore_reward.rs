//! APRR's exploration rewards (paper Eq. 1, 2 and 6; TASK.md section 7):
//! stage 1: R = slack + w delta d_obj + 0.2 sign(delta S_recep_visited) + R_stop, R_stop = +10
//! for a STOP within 3 m of the target, else -5; stage 2 adds 0.005 delta S_visited (newly
//! explored area, m^2). delta d_obj is the decrease of the geodesic distance to the target's
//! nearest viewpoint; the distance of the STOP test is the Euclidean floor distance to the nearest
//! candidate's centre (the paper's DTG); S_recep_visited counts the start-receptacle cells of the
//! agent's own map, S_visited its explored cells.

use serde::{Deserialize, Serialize};

/// The reward terms' weights (`[explore_reward]`; the slack and the distance weight are the
/// task's `slack_reward` and `distance_weight`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExploreRewardConfig {
    /// Weight of sign(delta S_recep_visited): newly seen start-receptacle cells (0.2).
    pub receptacle_weight: f32,
    /// A STOP this close (m, Euclidean to the nearest candidate) earns `stop_success` (3.0).
    pub stop_radius_m: f32,
    /// Reward of a STOP within `stop_radius_m` (+10).
    pub stop_success: f32,
    /// Reward of any other STOP (-5).
    pub stop_failure: f32,
    /// Weight per m^2 of newly explored area, stage 2 only (Eq. 6: 0.005).
    pub explored_weight: f32,
}

impl Default for ExploreRewardConfig {
    fn default() -> Self {
        Self {
            receptacle_weight: 0.2,
            stop_radius_m: 3.0,
            stop_success: 10.0,
            stop_failure: -5.0,
            explored_weight: 0.005,
        }
    }
}

impl ExploreRewardConfig {
    /// Checks every field's range, naming it.
    pub fn validate(&self) -> Result<(), String> {
        let finite = [
            (
                "explore_reward.receptacle_weight",
                self.receptacle_weight,
                0.0,
                10.0,
            ),
            (
                "explore_reward.stop_radius_m",
                self.stop_radius_m,
                0.0,
                20.0,
            ),
            (
                "explore_reward.stop_success",
                self.stop_success,
                -100.0,
                100.0,
            ),
            (
                "explore_reward.stop_failure",
                self.stop_failure,
                -100.0,
                100.0,
            ),
            (
                "explore_reward.explored_weight",
                self.explored_weight,
                0.0,
                1.0,
            ),
        ];
        for (field, v, lo, hi) in finite {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!(
                    "{field} = {v} is out of range, expected {lo}..={hi}"
                ));
            }
        }
        Ok(())
    }
}

/// What one step changed, as the reward reads it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExploreStep {
    /// Geodesic distance to the nearest viewpoint before and after the step (m).
    pub geodesic_before: f32,
    /// After the step.
    pub geodesic_after: f32,
    /// Start-receptacle cells of the agent's map before and after the step.
    pub receptacle_cells_before: usize,
    /// After the step.
    pub receptacle_cells_after: usize,
    /// Explored area of the agent's map before and after the step (m^2).
    pub explored_before_m2: f32,
    /// After the step.
    pub explored_after_m2: f32,
    /// The step was a STOP.
    pub stopped: bool,
    /// Euclidean floor distance to the nearest candidate's centre after the step (m).
    pub distance_to_target: f32,
}

/// The reward of `step`: Eq. 1-2, plus Eq. 6's explored-area term when `stage2`.
pub fn explore_reward(
    c: &ExploreRewardConfig,
    slack: f32,
    distance_weight: f32,
    stage2: bool,
    s: &ExploreStep,
) -> f32 {
    let progress = distance_weight * (s.geodesic_before - s.geodesic_after);
    let receptacle = c.receptacle_weight
        * sign(s.receptacle_cells_after as f32 - s.receptacle_cells_before as f32);
    let stop = match (s.stopped, s.distance_to_target <= c.stop_radius_m) {
        (false, _) => 0.0,
        (true, true) => c.stop_success,
        (true, false) => c.stop_failure,
    };
    let explored = if stage2 {
        c.explored_weight * (s.explored_after_m2 - s.explored_before_m2)
    } else {
        0.0
    };
    slack + progress + receptacle + stop + explored
}

/// -1, 0 or 1.
fn sign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step() -> ExploreStep {
        ExploreStep {
            geodesic_before: 5.0,
            geodesic_after: 4.75,
            receptacle_cells_before: 10,
            receptacle_cells_after: 10,
            explored_before_m2: 20.0,
            explored_after_m2: 20.0,
            stopped: false,
            distance_to_target: 4.0,
        }
    }

    #[test]
    fn a_forward_step_towards_the_target_earns_its_progress() {
        let c = ExploreRewardConfig::default();
        // -0.005 + 1.0 * 0.25
        let r = explore_reward(&c, -0.005, 1.0, false, &step());
        assert!((r - 0.245).abs() < 1e-6, "{r}");
    }

    #[test]
    fn a_stop_at_2_9_m_earns_10_and_at_3_1_m_costs_5() {
        let c = ExploreRewardConfig::default();
        let at = |d: f32| ExploreStep {
            geodesic_after: 5.0,
            stopped: true,
            distance_to_target: d,
            ..step()
        };
        assert!((explore_reward(&c, -0.005, 1.0, false, &at(2.9)) - 9.995).abs() < 1e-6);
        assert!((explore_reward(&c, -0.005, 1.0, false, &at(3.1)) - -5.005).abs() < 1e-6);
    }

    #[test]
    fn newly_seen_start_receptacle_cells_earn_0_2_whatever_their_number() {
        let c = ExploreRewardConfig::default();
        for more in [1, 250] {
            let s = ExploreStep {
                geodesic_after: 5.0,
                receptacle_cells_after: 10 + more,
                ..step()
            };
            let r = explore_reward(&c, -0.005, 1.0, false, &s);
            assert!((r - 0.195).abs() < 1e-6, "{r}");
        }
    }

    #[test]
    fn newly_explored_area_counts_in_stage_2_only() {
        let c = ExploreRewardConfig::default();
        let s = ExploreStep {
            geodesic_after: 5.0,
            explored_after_m2: 24.0,
            ..step()
        };
        // Stage 2: -0.005 + 0.005 * 4 m^2 = 0.015; stage 1 ignores the area.
        assert!((explore_reward(&c, -0.005, 1.0, true, &s) - 0.015).abs() < 1e-6);
        assert!((explore_reward(&c, -0.005, 1.0, false, &s) - -0.005).abs() < 1e-6);
    }

    #[test]
    fn out_of_range_weights_are_refused_by_name() {
        let c = ExploreRewardConfig {
            stop_radius_m: -1.0,
            ..ExploreRewardConfig::default()
        };
        assert!(
            c.validate()
                .unwrap_err()
                .contains("explore_reward.stop_radius_m = -1")
        );
    }
}

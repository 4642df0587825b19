//! The last-mile training task's parameters (`[last_mile]` of a training config with
//! `task.kind = "last-mile"`): where its short episodes start, their budget, the turn angle and
//! the reward of paper Eq. 7-9 (TASK.md section 7).

use serde::{Deserialize, Serialize};

/// The last-mile task (paper Sec. 3.5).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LastMileTaskConfig {
    /// Steps a training episode may take before it ends without a STOP (100).
    pub budget_steps: u32,
    /// Turn angle of TURN_LEFT / TURN_RIGHT, degrees (alpha: 15; 30 for the ablation).
    pub turn_deg: f32,
    /// Share of the episodes that start where Rule* called STOP on a train episode, with Rule*'s
    /// map; the rest (less `near_start_share`) start at a random pose near a candidate with the
    /// target in view (0.5).
    pub stop_start_share: f32,
    /// Share of the episodes that start near a miss (ours): a gathered Rule* STOP's episode and
    /// map, the agent moved to a random pose whose geodesic distance to the nearest viewpoint is
    /// within `near_min_m`-`near_max_m`, heading towards a candidate within `near_heading_deg`:
    /// a turn or a few steps from success, where Rule*'s failed STOPs that a last mile can mend
    /// stand (0: none; at most 1 - `stop_start_share`).
    pub near_start_share: f32,
    /// Nearest geodesic distance of a near-miss start to a viewpoint, m (0.0).
    pub near_min_m: f32,
    /// Farthest geodesic distance of a near-miss start to a viewpoint, m (0.6).
    pub near_max_m: f32,
    /// Largest angle between a near-miss start's heading and the direction to the candidate,
    /// degrees (90).
    pub near_heading_deg: f32,
    /// Train episodes Rule* is run on to gather its STOP poses and maps (those that end at the
    /// step limit give none) (200).
    pub stop_episodes: u32,
    /// Nearest distance of a random start from the candidate's centre, m (0.5).
    pub random_min_m: f32,
    /// Farthest distance of a random start from the candidate's centre, m (3.0).
    pub random_max_m: f32,
    /// Largest angle between a random start's heading and the direction to the candidate,
    /// degrees (20: the target is in view).
    pub random_heading_deg: f32,
    /// Reward per step (-0.005, Eq. 7).
    pub slack_reward: f32,
    /// Weight of the decrease of the geodesic distance to the nearest viewpoint, per m (0.5).
    pub distance_weight: f32,
    /// Weight of each of sign(dMaskIoU), sign(dBoxIoU), sign(dConf) (0.2, Eq. 8).
    pub perception_weight: f32,
    /// Reward of a STOP within `stop_distance_m` of a viewpoint facing it (+10, Eq. 9).
    pub stop_reward: f32,
    /// Reward of any other STOP (-5, Eq. 9).
    pub stop_penalty: f32,
    /// A rewarded STOP's largest distance to the nearest viewpoint, m (0.1).
    pub stop_distance_m: f32,
    /// A rewarded STOP's largest |theta - theta_v|, degrees (15).
    pub stop_angle_deg: f32,
    /// An episode that spends its budget ends as if the policy had called STOP there, with
    /// Eq. 9's STOP reward, as an evaluation stops the robot at the budget (ours; false: it ends
    /// without a STOP term, so that turning in place until the budget runs out costs only the
    /// slack, less than a failed STOP's penalty).
    pub budget_ends_with_stop: bool,
}

impl Default for LastMileTaskConfig {
    fn default() -> Self {
        Self {
            budget_steps: 100,
            turn_deg: 15.0,
            stop_start_share: 0.5,
            near_start_share: 0.0,
            near_min_m: 0.0,
            near_max_m: 0.6,
            near_heading_deg: 90.0,
            stop_episodes: 200,
            random_min_m: 0.5,
            random_max_m: 3.0,
            random_heading_deg: 20.0,
            slack_reward: -0.005,
            distance_weight: 0.5,
            perception_weight: 0.2,
            stop_reward: 10.0,
            stop_penalty: -5.0,
            stop_distance_m: 0.1,
            stop_angle_deg: 15.0,
            budget_ends_with_stop: false,
        }
    }
}

impl LastMileTaskConfig {
    /// Checks every field, naming the first bad one.
    pub fn validate(&self) -> Result<(), aprr_config::RangeError> {
        use aprr_config::{check_count, check_f32};
        check_count("last_mile.budget_steps", self.budget_steps, 1, 800)?;
        check_f32("last_mile.turn_deg", self.turn_deg, 1.0, 180.0)?;
        check_f32(
            "last_mile.stop_start_share",
            self.stop_start_share,
            0.0,
            1.0,
        )?;
        check_f32(
            "last_mile.near_start_share",
            self.near_start_share,
            0.0,
            1.0 - self.stop_start_share,
        )?;
        check_f32("last_mile.near_min_m", self.near_min_m, 0.0, 5.0)?;
        check_f32(
            "last_mile.near_max_m",
            self.near_max_m,
            self.near_min_m,
            5.0,
        )?;
        check_f32(
            "last_mile.near_heading_deg",
            self.near_heading_deg,
            0.0,
            180.0,
        )?;
        check_count("last_mile.stop_episodes", self.stop_episodes, 0, 100_000)?;
        check_f32("last_mile.random_min_m", self.random_min_m, 0.0, 10.0)?;
        check_f32(
            "last_mile.random_max_m",
            self.random_max_m,
            self.random_min_m,
            10.0,
        )?;
        check_f32(
            "last_mile.random_heading_deg",
            self.random_heading_deg,
            0.0,
            180.0,
        )?;
        check_f32("last_mile.slack_reward", self.slack_reward, -100.0, 100.0)?;
        check_f32(
            "last_mile.distance_weight",
            self.distance_weight,
            -100.0,
            100.0,
        )?;
        check_f32(
            "last_mile.perception_weight",
            self.perception_weight,
            -100.0,
            100.0,
        )?;
        check_f32("last_mile.stop_reward", self.stop_reward, -1000.0, 1000.0)?;
        check_f32("last_mile.stop_penalty", self.stop_penalty, -1000.0, 1000.0)?;
        check_f32("last_mile.stop_distance_m", self.stop_distance_m, 0.01, 5.0)?;
        check_f32("last_mile.stop_angle_deg", self.stop_angle_deg, 0.1, 180.0)
    }
}

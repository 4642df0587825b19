//! The last mile's privileged teacher (ours, a warm start for behaviour cloning / DAgger only):
//! from the simulator's geometry it plans the final approach (the fewest turns and steps to a
//! pose within the STOP tolerance of a viewpoint, facing the candidate) and, farther away,
//! follows the geodesic field; then it stops. The policy never sees what it sees; PPO on Eq. 7-9 takes over
//! from the cloned policy.

use crate::last_mile_reward::{StopPlace, stop_succeeds};
use crate::last_mile_task::LastMileTaskConfig;
use aprr_sim::Env;
use aprr_types::{Action, wrap_angle};
use glam::Vec2;

/// Directions tried for the geodesic field's steepest descent.
const DIRECTIONS: usize = 24;
/// Most forward steps of a final-approach plan.
const PLAN_STEPS: usize = 5;

/// The teacher's action in `env`'s current state, turning by `turn_deg`: the first action of
/// the shortest plan "turn k times, step forward n times, turn to face the candidate" that ends
/// at a rewarded STOP (Eq. 9) when one exists within `PLAN_STEPS` steps, else a step down the
/// geodesic field towards the viewpoints.
pub fn viewpoint_expert_action(env: &Env, config: &LastMileTaskConfig, turn_deg: f32) -> Action {
    let (Some(p), Some(geometry), Some(home)) = (env.privileged(), env.geometry(), env.home())
    else {
        return Action::Stop;
    };
    let pos = Vec2::new(p.pose.x, p.pose.y);
    let here = StopPlace {
        distance_m: p.euclidean_to_viewpoint,
        yaw_error: p.viewpoint_yaw_error,
    };
    if stop_succeeds(config, here) {
        return Action::Stop;
    }
    let turn = turn_deg.to_radians();
    let turn_towards = |heading: f32| {
        if wrap_angle(heading - p.pose.yaw) > 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    };
    if let Some(action) = final_approach(env, config, p.pose, turn) {
        return action;
    }
    let step = env.config().nav.forward_m;
    let landing = pos + Vec2::from_angle(p.pose.yaw) * step;
    let free = home.nav.segment_is_free(pos, landing);
    let heading = steepest_descent(env, pos, step).unwrap_or(p.pose.yaw);
    let aligned = wrap_angle(heading - p.pose.yaw).abs() <= turn / 2.0 + 1e-3;
    let field = &geometry.field;
    if aligned && free && field.distance_at(landing) < field.distance_at(pos) + 0.05 {
        Action::MoveForward
    } else {
        turn_towards(heading)
    }
}

/// The first action of the cheapest plan (turns + steps + turns to face) from `pose` that ends
/// at a rewarded STOP, if any ends there within `PLAN_STEPS` forward steps.
fn final_approach(
    env: &Env,
    config: &LastMileTaskConfig,
    pose: aprr_types::Pose2,
    turn: f32,
) -> Option<Action> {
    let (geometry, home) = (env.geometry()?, env.home()?);
    let step = env.config().nav.forward_m;
    let half_turns = (std::f32::consts::PI / turn).round() as i32;
    let tolerance = config.stop_angle_deg.to_radians();
    let mut best: Option<(u32, Action)> = None;
    for k in -half_turns..=half_turns {
        let yaw = pose.yaw + k as f32 * turn;
        let mut at = Vec2::new(pose.x, pose.y);
        for n in 0..=PLAN_STEPS {
            if n > 0 {
                let to = at + Vec2::from_angle(yaw) * step;
                if !home.nav.segment_is_free(at, to) {
                    break;
                }
                at = to;
            }
            let Some((d, v)) = geometry.nearest_viewpoint(at) else {
                break;
            };
            if d >= config.stop_distance_m {
                continue;
            }
            let error = wrap_angle(v.viewpoint.yaw - yaw);
            let facing = if error.abs() < tolerance {
                0
            } else {
                ((error.abs() - tolerance) / turn).floor() as u32 + 1
            };
            let cost = k.unsigned_abs() + n as u32 + facing;
            let first = if k > 0 {
                Action::TurnLeft
            } else if k < 0 {
                Action::TurnRight
            } else if n > 0 {
                Action::MoveForward
            } else if error > 0.0 {
                Action::TurnLeft
            } else {
                Action::TurnRight
            };
            if best.is_none_or(|(c, _)| cost < c) {
                best = Some((cost, first));
            }
        }
    }
    best.map(|(_, a)| a)
}
/// The heading of the free step of length `step` that lowers the geodesic field most.
fn steepest_descent(env: &Env, pos: Vec2, step: f32) -> Option<f32> {
    let (geometry, home) = (env.geometry()?, env.home()?);
    (0..DIRECTIONS)
        .map(|k| k as f32 * std::f32::consts::TAU / DIRECTIONS as f32)
        .filter_map(|a| {
            let to = pos + Vec2::from_angle(a) * step;
            home.nav
                .segment_is_free(pos, to)
                .then(|| (geometry.field.distance_at(to), a))
        })
        .filter(|(d, _)| d.is_finite())
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, a)| a)
}

//! The last mile's privileged teacher (ours, a warm start for behaviour cloning / DAgger only):
//! from the simulator's geometry it turns and steps towards the nearest viewpoint, turns to face
//! the candidate there and stops. The policy never sees what it sees; PPO on Eq. 7-9 takes over
//! from the cloned policy.

use crate::last_mile_reward::{StopPlace, stop_succeeds};
use crate::last_mile_task::LastMileTaskConfig;
use aprr_sim::Env;
use aprr_types::{Action, wrap_angle};
use glam::Vec2;

/// Directions tried for the geodesic field's steepest descent.
const DIRECTIONS: usize = 24;
/// Within this distance of the nearest viewpoint (m), head straight for it.
const NEAR_M: f32 = 0.5;

/// The teacher's action in `env`'s current state, turning by `turn_deg`.
pub fn viewpoint_expert_action(env: &Env, config: &LastMileTaskConfig, turn_deg: f32) -> Action {
    let (Some(p), Some(geometry), Some(home)) = (env.privileged(), env.geometry(), env.home())
    else {
        return Action::Stop;
    };
    let pos = Vec2::new(p.pose.x, p.pose.y);
    let Some((d, v)) = geometry.nearest_viewpoint(pos) else {
        return Action::Stop;
    };
    let turn_towards = |heading: f32| {
        if wrap_angle(heading - p.pose.yaw) > 0.0 {
            Action::TurnLeft
        } else {
            Action::TurnRight
        }
    };
    let place = StopPlace {
        distance_m: d,
        yaw_error: p.viewpoint_yaw_error,
    };
    if stop_succeeds(config, place) {
        return Action::Stop;
    }
    if d < config.stop_distance_m {
        return turn_towards(v.viewpoint.yaw);
    }
    let step = env.config().nav.forward_m;
    let landing = pos + Vec2::from_angle(p.pose.yaw) * step;
    let free = home.nav.segment_is_free(pos, landing);
    let lands_at_viewpoint = geometry
        .nearest_viewpoint(landing)
        .is_some_and(|(e, _)| e < config.stop_distance_m);
    if free && lands_at_viewpoint {
        return Action::MoveForward;
    }
    let heading = if d < NEAR_M {
        let to = v.viewpoint.position - pos;
        to.y.atan2(to.x)
    } else {
        steepest_descent(env, pos, step).unwrap_or(p.pose.yaw)
    };
    let aligned = wrap_angle(heading - p.pose.yaw).abs() <= turn_deg.to_radians() / 2.0 + 1e-3;
    let field = &geometry.field;
    if aligned && free && field.distance_at(landing) < field.distance_at(pos) + 0.05 {
        Action::MoveForward
    } else {
        turn_towards(heading)
    }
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

//! Planar poses.

use std::f32::consts::{PI, TAU};

/// A planar pose: position in metres, yaw in radians counter-clockwise from +x.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Pose2 {
    /// x, metres.
    pub x: f32,
    /// y, metres.
    pub y: f32,
    /// Heading, radians, counter-clockwise from +x.
    pub yaw: f32,
}

impl Pose2 {
    /// A pose from its parts.
    pub fn new(x: f32, y: f32, yaw: f32) -> Self {
        Self { x, y, yaw }
    }

    /// Euclidean distance between the positions (m).
    pub fn distance(&self, other: &Pose2) -> f32 {
        ((self.x - other.x).powi(2) + (self.y - other.y).powi(2)).sqrt()
    }

    /// `other` expressed in this pose's frame: `(forward, left, relative yaw)`.
    pub fn relative(&self, other: &Pose2) -> (f32, f32, f32) {
        let (dx, dy) = (other.x - self.x, other.y - self.y);
        let (s, c) = self.yaw.sin_cos();
        (
            c * dx + s * dy,
            -s * dx + c * dy,
            wrap_angle(other.yaw - self.yaw),
        )
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f32) -> f32 {
    let mut w = a.rem_euclid(TAU);
    if w > PI {
        w -= TAU;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_and_relative() {
        assert!((wrap_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-6);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-6);
        let a = Pose2::new(1.0, 1.0, PI / 2.0);
        let b = Pose2::new(1.0, 3.0, PI);
        let (f, l, y) = a.relative(&b);
        assert!((f - 2.0).abs() < 1e-6 && l.abs() < 1e-6 && (y - PI / 2.0).abs() < 1e-6);
    }
}

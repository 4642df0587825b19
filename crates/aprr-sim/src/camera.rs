//! The head camera: pinhole intrinsics from the horizontal field of view, and its pose.

use crate::config::CameraConfig;
use aprr_types::Pose2;
use glam::Vec3;

/// A posed pinhole camera. Image row 0 is the top; pixel centres are at (c + 0.5, r + 0.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Image height in pixels.
    pub height: usize,
    /// Image width in pixels.
    pub width: usize,
    /// Focal length in pixels (square pixels; `fx = (W / 2) / tan(hfov / 2)`).
    pub focal: f32,
    /// Optical centre in the world (m).
    pub origin: Vec3,
    /// Unit optical axis (camera +z) in the world.
    pub forward: Vec3,
    /// Unit image-right axis in the world.
    pub right: Vec3,
    /// Unit image-up axis in the world.
    pub up: Vec3,
    /// Depth beyond which returns are clipped (m).
    pub max_depth: f32,
}

impl Camera {
    /// The head camera of an agent standing at `pose` (yaw in rad), as `config` describes it.
    pub fn from_agent(config: &CameraConfig, pose: Pose2) -> Self {
        let tilt = config.tilt_deg.to_radians();
        let (sy, cy) = pose.yaw.sin_cos();
        let (st, ct) = tilt.sin_cos();
        let forward = Vec3::new(ct * cy, ct * sy, st);
        let right = Vec3::new(sy, -cy, 0.0);
        let up = right.cross(forward);
        let focal = (config.width as f32 / 2.0) / (config.hfov_deg.to_radians() / 2.0).tan();
        Self {
            height: config.height,
            width: config.width,
            focal,
            origin: Vec3::new(pose.x, pose.y, config.height_m),
            forward,
            right,
            up,
            max_depth: config.max_depth_m,
        }
    }

    /// Camera-space direction `(x right, y up, z forward)` of pixel (r, c), not normalised (z = 1).
    pub fn pixel_direction_camera(&self, r: usize, c: usize) -> Vec3 {
        let x = (c as f32 + 0.5 - self.width as f32 / 2.0) / self.focal;
        let y = -(r as f32 + 0.5 - self.height as f32 / 2.0) / self.focal;
        Vec3::new(x, y, 1.0)
    }

    /// Rotates a camera-space vector into the world frame.
    pub fn to_world(&self, v: Vec3) -> Vec3 {
        self.right * v.x + self.up * v.y + self.forward * v.z
    }

    /// World point to camera space `(x right, y up, z forward)`.
    pub fn to_camera(&self, p: Vec3) -> Vec3 {
        let q = p - self.origin;
        Vec3::new(q.dot(self.right), q.dot(self.up), q.dot(self.forward))
    }

    /// Projects a camera-space point with z > 0 to continuous pixel coordinates `(col, row)`.
    pub fn project_camera(&self, q: Vec3) -> (f32, f32) {
        let col = q.x / q.z * self.focal + self.width as f32 / 2.0;
        let row = -q.y / q.z * self.focal + self.height as f32 / 2.0;
        (col, row)
    }
}

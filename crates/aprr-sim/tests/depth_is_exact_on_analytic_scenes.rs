//! Depth of analytic scenes is exact: a box face at a known distance and the floor seen at a
//! known tilt, compared per pixel with closed-form values computed independently of the renderer.

use aprr_sim::{
    Camera, CameraConfig, Cuboid, Frame, Instance, InstanceKind, Renderer, Scene, Shape,
};
use aprr_types::{InstanceId, Pose2};
use glam::Vec3;

fn camera(tilt_deg: f32) -> (CameraConfig, Camera) {
    let cfg = CameraConfig {
        height: 160,
        width: 120,
        tilt_deg,
        ..CameraConfig::default()
    };
    let cam = Camera::from_agent(&cfg, Pose2::new(0.0, 0.0, 0.0));
    (cfg, cam)
}

/// Unnormalised camera-space direction with unit z (so the z-depth of a hit is its ray parameter).
fn pixel(cfg: &CameraConfig, r: usize, c: usize) -> (f32, f32) {
    let f = (cfg.width as f32 / 2.0) / (cfg.hfov_deg.to_radians() / 2.0).tan();
    (
        (c as f32 + 0.5 - cfg.width as f32 / 2.0) / f,
        -(r as f32 + 0.5 - cfg.height as f32 / 2.0) / f,
    )
}

#[test]
fn box_face_at_three_metres_and_level_floor() {
    let (cfg, cam) = camera(0.0);
    let mut scene = Scene::new();
    let id = scene.add_instance(Instance {
        kind: InstanceKind::Wall,
        color: [200; 3],
        texture_freq: 1.0,
    });
    scene.add_solid(
        id,
        Shape::Cuboid(Cuboid::new(
            Vec3::new(3.0, -5.0, 0.0),
            Vec3::new(4.0, 5.0, 3.0),
        )),
    );
    let mut frame = Frame::default();
    Renderer::new().render(&scene, &cam, &mut frame);
    let (mut box_px, mut floor_px) = (0, 0);
    for r in 0..cfg.height {
        for c in 0..cfg.width {
            let (x, y) = pixel(&cfg, r, c);
            // World direction with yaw 0 and no tilt: forward +x, right -y, up +z.
            let z_at_box = cfg.height_m + 3.0 * y;
            let box_hit = (0.0..=3.0).contains(&z_at_box) && (3.0 * x).abs() <= 5.0;
            let floor = if y < 0.0 {
                cfg.height_m / -y
            } else {
                f32::INFINITY
            };
            let (expected, inst) = if box_hit && 3.0 <= floor {
                (3.0, id)
            } else {
                (floor, Scene::FLOOR)
            };
            let got = frame.depth.at(r, c);
            assert!(
                (got - expected.min(cfg.max_depth_m)).abs() < 1e-4,
                "pixel ({r},{c}): {got} vs {expected}"
            );
            assert_eq!(
                frame.instances.data[r * cfg.width + c],
                inst,
                "pixel ({r},{c})"
            );
            if inst == id {
                box_px += 1
            } else {
                floor_px += 1
            }
        }
    }
    assert!(
        box_px > 1000 && floor_px > 1000,
        "both surfaces are in view: {box_px} {floor_px}"
    );
}

#[test]
fn floor_at_minus_thirty_degrees_tilt() {
    let (cfg, cam) = camera(-30.0);
    let scene = Scene::new();
    let mut frame = Frame::default();
    Renderer::new().render(&scene, &cam, &mut frame);
    let t = cfg.tilt_deg.to_radians();
    let mut clipped = 0;
    for r in 0..cfg.height {
        for c in 0..cfg.width {
            let (_, y) = pixel(&cfg, r, c);
            // up = (-sin t, 0, cos t), forward = (cos t, 0, sin t): the z of the direction is
            // y cos t + sin t, negative below the horizon.
            let dz = y * t.cos() + t.sin();
            let got = frame.depth.at(r, c);
            if dz < 0.0 {
                let expected = (cfg.height_m / -dz).min(cfg.max_depth_m);
                clipped += usize::from(expected == cfg.max_depth_m);
                assert!(
                    (got - expected).abs() < 1e-4,
                    "pixel ({r},{c}): {got} vs {expected}"
                );
                assert_eq!(frame.instances.data[r * cfg.width + c], Scene::FLOOR);
            } else {
                assert_eq!(got, 0.0, "pixel ({r},{c}) above the horizon has no return");
                assert_eq!(frame.instances.data[r * cfg.width + c], InstanceId::NONE);
            }
        }
    }
    assert!(clipped > 0, "the top rows reach past the 10 m clip");
}

//! Viewpoints of objects (OVMM, TASK.md section 1): points of a 0.15 m world-aligned grid over the
//! object's footprint grown by 1 m that are navigable (in the main region), within 1 m of the
//! object, and from which the object covers at least 0.001 of a 160x120 frame when facing it.

use crate::camera::Camera;
use crate::config::{CameraConfig, EpisodeConfig};
use crate::home::{Home, PlacedObject, Viewpoint};
use crate::renderer::Renderer;
use aprr_types::Pose2;
use glam::Vec2;

/// The viewpoints of every object of `home`, in object order.
///
/// Sequential on purpose: homes are generated inside `HomeLibrary`'s once-cells, often from rayon
/// tasks. A parallel loop here would let the generating worker, while it waits for its loop, steal
/// another task that asks for the same home and block forever on the cell it is filling (seen:
/// `aprr reproduce` hung at its start, two rows drawing the val episodes at once). Callers get
/// their parallelism across homes.
pub fn compute_viewpoints(home: &Home, config: &EpisodeConfig) -> Vec<Vec<Viewpoint>> {
    let mut renderer = Renderer::new();
    home.objects
        .iter()
        .map(|o| object_viewpoints(home, o, config, &mut renderer))
        .collect()
}

/// Viewpoints of one object.
pub fn object_viewpoints(
    home: &Home,
    o: &PlacedObject,
    config: &EpisodeConfig,
    renderer: &mut Renderer,
) -> Vec<Viewpoint> {
    // Coverage is always measured at the benchmark's 160x120, whatever the render resolution.
    let camera_config = CameraConfig::default();
    let step = config.viewpoint_grid_m;
    let reach = config.viewpoint_max_distance_m;
    let area = o.footprint.grown(reach);
    let (i0, i1) = (
        (area.min.x / step).ceil() as i64,
        (area.max.x / step).floor() as i64,
    );
    let (j0, j1) = (
        (area.min.y / step).ceil() as i64,
        (area.max.y / step).floor() as i64,
    );
    let target = o.center.truncate();
    let mut out = Vec::new();
    for j in j0..=j1 {
        for i in i0..=i1 {
            let p = Vec2::new(i as f32 * step, j as f32 * step);
            if (p - target).length() > reach
                || home.nav.component_at(p) != Some(home.main_component)
            {
                continue;
            }
            let yaw = (target - p).to_angle();
            let camera = Camera::from_agent(&camera_config, Pose2::new(p.x, p.y, yaw));
            let cov = renderer.instance_coverage(&home.scene, &camera, o.id);
            if cov.fraction() >= config.viewpoint_min_coverage {
                out.push(Viewpoint {
                    position: p,
                    yaw,
                    coverage: cov.fraction(),
                    visible_fraction: cov.visible_fraction(),
                });
            }
        }
    }
    out
}

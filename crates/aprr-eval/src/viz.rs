//! Pictures of evaluated episodes: the agent's semantic map at the end with the trajectory, the
//! start, the stop, the candidates and their viewpoints; a top-down view of the true home with the
//! same; and a strip of the last egocentric frames.

use crate::error::{EvalError, EvalResult, io_error};
use crate::run_episode::Trajectory;
use aprr_map::{Overlay, SemanticMap, map_image};
use aprr_sim::{Env, Episode, EpisodeGeometry, Home, TopDown};
use aprr_types::{Pose2, RgbImage};
use glam::Vec2;
use std::path::Path;

/// Writes an RGB image as PNG.
pub fn save_rgb(path: &Path, img: &RgbImage) -> EvalResult<()> {
    image::save_buffer(
        path,
        &img.data,
        img.width as u32,
        img.height as u32,
        image::ColorType::Rgb8,
    )
    .map_err(|e| EvalError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

/// Writes `viz/episode_NNNN_map.png` (over the agent's semantic map, when it keeps one),
/// `viz/episode_NNNN_topdown.png` and `viz/episode_NNNN_frames.png` under `out`.
pub fn write_viz(
    out: &Path,
    env: &Env,
    episode: &Episode,
    trajectory: &Trajectory,
    map: Option<&SemanticMap>,
) -> EvalResult<()> {
    let dir = out.join("viz");
    std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
    let (Some(home), Some(geometry)) = (env.home(), env.geometry()) else {
        return Ok(());
    };
    if let Some(map) = map {
        let img = semantic_map_image(map, home, geometry, episode, trajectory);
        save_rgb(
            &dir.join(format!("episode_{:04}_map.png", episode.id.0)),
            &img,
        )?;
    }
    let mut top = TopDown::new(home, 20.0);
    for v in &geometry.viewpoints {
        top.dot(v.viewpoint.position, 1, [0, 170, 0]);
    }
    for &o in &geometry.candidates {
        top.fill_rect(home.objects[o].footprint.grown(0.08), [230, 0, 200]);
    }
    for w in trajectory.poses.windows(2) {
        top.line(
            Vec2::new(w[0].x, w[0].y),
            Vec2::new(w[1].x, w[1].y),
            [30, 60, 230],
        );
    }
    top.pose(episode.start, [220, 30, 30]);
    if let Some(last) = trajectory.poses.last() {
        top.pose(*last, [250, 200, 0]);
    }
    save_rgb(
        &dir.join(format!("episode_{:04}_topdown.png", episode.id.0)),
        &top.image,
    )?;
    if let Some(first) = trajectory.frames.first() {
        let (h, w) = (first.height, first.width);
        let mut strip = RgbImage::new(h, w * trajectory.frames.len());
        for (k, f) in trajectory.frames.iter().enumerate() {
            for r in 0..h {
                let dst = 3 * (r * strip.width + k * w);
                strip.data[dst..dst + 3 * w].copy_from_slice(&f.data[3 * r * w..3 * (r + 1) * w]);
            }
        }
        save_rgb(
            &dir.join(format!("episode_{:04}_frames.png", episode.id.0)),
            &strip,
        )?;
    }
    Ok(())
}

/// The agent's map with the true candidates (magenta) and viewpoints (green), the trajectory
/// (blue), the start (red) and the last pose (yellow), all taken to the map's frame (the
/// episode start's: x forward, y left).
fn semantic_map_image(
    map: &SemanticMap,
    home: &Home,
    geometry: &EpisodeGeometry,
    episode: &Episode,
    trajectory: &Trajectory,
) -> RgbImage {
    let cell = map.geometry().cell;
    let to_map = |p: Vec2| {
        let (f, l, _) = episode.start.relative(&Pose2::new(p.x, p.y, 0.0));
        map.cell_index(Vec2::new(f, l))
    };
    let mut candidates = Vec::new();
    for &o in &geometry.candidates {
        let r = home.objects[o].footprint.grown(0.05);
        let n = (r.size() / (0.5 * cell)).ceil();
        for i in 0..=n.x as usize {
            for j in 0..=n.y as usize {
                let p = r.min + Vec2::new(i as f32, j as f32) * r.size() / n.max(Vec2::ONE);
                candidates.extend(to_map(p));
            }
        }
    }
    let viewpoints: Vec<usize> = geometry
        .viewpoints
        .iter()
        .filter_map(|v| to_map(v.viewpoint.position))
        .collect();
    let mut path = Vec::new();
    for w in trajectory.poses.windows(2) {
        let (a, b) = (Vec2::new(w[0].x, w[0].y), Vec2::new(w[1].x, w[1].y));
        let n = ((a.distance(b) / (0.5 * cell)).ceil() as usize).max(1);
        path.extend((0..=n).filter_map(|k| to_map(a.lerp(b, k as f32 / n as f32))));
    }
    let point = |p: Option<&Pose2>| -> Vec<usize> {
        let Some(p) = p else { return Vec::new() };
        let offsets = (-3..=3).flat_map(|i| (-3..=3).map(move |j| Vec2::new(i as f32, j as f32)));
        offsets
            .filter(|o| o.length() <= 3.0)
            .filter_map(|o| to_map(Vec2::new(p.x, p.y) + o * cell))
            .collect()
    };
    let (start, stop) = (point(Some(&episode.start)), point(trajectory.poses.last()));
    let overlays = [
        Overlay {
            cells: &candidates,
            color: [230, 0, 200],
        },
        Overlay {
            cells: &viewpoints,
            color: [0, 170, 0],
        },
        Overlay {
            cells: &path,
            color: [30, 60, 230],
        },
        Overlay {
            cells: &start,
            color: [220, 30, 30],
        },
        Overlay {
            cells: &stop,
            color: [250, 200, 0],
        },
    ];
    map_image(map, &overlays, 2)
}

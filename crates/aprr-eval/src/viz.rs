//! Pictures of evaluated episodes: a top-down view of the home with the trajectory, the start,
//! the stop, the candidates and their viewpoints; and a strip of the last egocentric frames.

use crate::error::{EvalError, EvalResult, io_error};
use crate::run_episode::Trajectory;
use aprr_sim::{Env, Episode, TopDown};
use aprr_types::RgbImage;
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

/// Writes `viz/episode_NNNN_topdown.png` and `viz/episode_NNNN_frames.png` under `out`.
pub fn write_viz(
    out: &Path,
    env: &Env,
    episode: &Episode,
    trajectory: &Trajectory,
) -> EvalResult<()> {
    let dir = out.join("viz");
    std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
    let (Some(home), Some(geometry)) = (env.home(), env.geometry()) else {
        return Ok(());
    };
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

//! Pictures of evaluated episodes: the agent's semantic map at the end with the trajectory, the
//! start, the stop, the candidates and their viewpoints; a top-down view of the true home with the
//! same; a strip of the last egocentric frames; and, when a last mile took over, a close-up of it
//! (`_last_mile.png`, 100 px per m: viewpoints green, the candidates magenta, the exploration's
//! path blue, the last mile's orange, the hand-over pose white, the final pose yellow, each pose
//! with a black heading tick).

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
/// `viz/episode_NNNN_topdown.png` and `viz/episode_NNNN_frames.png` under `out`. With APRR's
/// `lambdas` (one per exploration step) the top-down path is coloured by lambda: blue where the
/// rules decide, red where the learned policy does.
pub fn write_viz(
    out: &Path,
    env: &Env,
    episode: &Episode,
    trajectory: &Trajectory,
    map: Option<&SemanticMap>,
    hand_over: Option<u32>,
    lambdas: Option<&[f32]>,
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
    for (k, w) in trajectory.poses.windows(2).enumerate() {
        let colour = lambdas
            .and_then(|l| l.get(k))
            .map_or([30, 60, 230], |&l| lambda_colour(l));
        top.line(Vec2::new(w[0].x, w[0].y), Vec2::new(w[1].x, w[1].y), colour);
    }
    top.pose(episode.start, [220, 30, 30]);
    if let Some(last) = trajectory.poses.last() {
        top.pose(*last, [250, 200, 0]);
    }
    save_rgb(
        &dir.join(format!("episode_{:04}_topdown.png", episode.id.0)),
        &top.image,
    )?;
    if let Some(step) = hand_over {
        let img = last_mile_close_up(home, geometry, trajectory, step as usize);
        save_rgb(
            &dir.join(format!("episode_{:04}_last_mile.png", episode.id.0)),
            &img,
        )?;
    }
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

/// APRR's path colour at lambda `l`: blue where the rules decide (0), red where the learned
/// policy does (1), purple between.
fn lambda_colour(l: f32) -> [u8; 3] {
    let l = l.clamp(0.0, 1.0);
    let mix = |a: f32, b: f32| (a + (b - a) * l).round() as u8;
    [mix(30.0, 230.0), mix(60.0, 20.0), mix(230.0, 20.0)]
}

/// Pixels per metre of the last mile's close-up.
const CLOSE_UP_PX_PER_M: f32 = 100.0;

/// The last mile from the hand-over pose (`trajectory.poses[step]`) on, over the true home, cut to
/// the poses and the nearest candidate with 1 m around them.
fn last_mile_close_up(
    home: &Home,
    geometry: &EpisodeGeometry,
    trajectory: &Trajectory,
    step: usize,
) -> RgbImage {
    let poses = &trajectory.poses;
    let step = step.min(poses.len() - 1);
    let at = |p: &Pose2| Vec2::new(p.x, p.y);
    let mut top = TopDown::new(home, CLOSE_UP_PX_PER_M);
    for v in &geometry.viewpoints {
        top.dot(v.viewpoint.position, 2, [0, 170, 0]);
    }
    for &o in &geometry.candidates {
        top.fill_rect(home.objects[o].footprint.grown(0.03), [230, 0, 200]);
    }
    for (k, w) in poses.windows(2).enumerate() {
        let colour = if k < step {
            [30, 60, 230]
        } else {
            [255, 130, 0]
        };
        top.line(at(&w[0]), at(&w[1]), colour);
    }
    top.pose(poses[step], [255, 255, 255]);
    top.pose(*poses.last().expect("poses"), [250, 200, 0]);
    let mut points: Vec<Vec2> = poses[step..].iter().map(at).collect();
    if let Some(o) = geometry.candidates.iter().min_by(|&&a, &&b| {
        let d = |o: usize| home.objects[o].center.truncate().distance(points[0]);
        d(a).total_cmp(&d(b))
    }) {
        points.push(home.objects[*o].center.truncate());
    }
    let lo = points.iter().fold(Vec2::splat(f32::MAX), |m, p| m.min(*p)) - Vec2::ONE;
    let hi = points.iter().fold(Vec2::splat(f32::MIN), |m, p| m.max(*p)) + Vec2::ONE;
    let (x0, y1) = top.to_pixel(lo);
    let (x1, y0) = top.to_pixel(hi);
    crop(&top.image, (x0, y0), (x1, y1))
}

/// The pixels of `img` from `(x0, y0)` to `(x1, y1)` inclusive, clamped to the image.
fn crop(img: &RgbImage, (x0, y0): (i64, i64), (x1, y1): (i64, i64)) -> RgbImage {
    let clamp = |v: i64, n: usize| v.clamp(0, n as i64 - 1) as usize;
    let (x0, x1) = (clamp(x0, img.width), clamp(x1, img.width));
    let (y0, y1) = (clamp(y0, img.height), clamp(y1, img.height));
    let (w, h) = (x1 + 1 - x0, y1 + 1 - y0);
    let mut out = RgbImage::new(h, w);
    for r in 0..h {
        let src = 3 * ((y0 + r) * img.width + x0);
        out.data[3 * r * w..3 * (r + 1) * w].copy_from_slice(&img.data[src..src + 3 * w]);
    }
    out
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A 4 x 3 image whose pixel (x, y) holds x + 10 y: the crop of columns 1-2, rows 1-2 holds
    /// 11, 12, 21, 22; a box beyond the image is clamped to it.
    #[test]
    fn crops_are_the_pixels_inside_the_box() {
        let mut img = RgbImage::new(3, 4);
        for y in 0..3 {
            for x in 0..4 {
                let i = 3 * (y * 4 + x);
                img.data[i..i + 3].fill((x + 10 * y) as u8);
            }
        }
        let c = crop(&img, (1, 1), (2, 2));
        assert_eq!((c.width, c.height), (2, 2));
        let firsts: Vec<u8> = c.data.chunks(3).map(|p| p[0]).collect();
        assert_eq!(firsts, vec![11, 12, 21, 22]);
        let all = crop(&img, (-5, -5), (40, 40));
        assert_eq!((all.width, all.height), (4, 3));
        assert_eq!(all.data, img.data);
    }
}

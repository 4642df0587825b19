//! Ray-cast renderer: depth (z-depth, m), RGB (category colour, Lambert shading, per-instance texture)
//! and instance ids for any resolution. Shading is the only work RGB alone needs (about 60% of a
//! simulator step at 160x120, docs/BENCHMARKS.md): [`Renderer::render_without_rgb`] skips it for
//! consumers that read depth and instance ids only.
//!
//! All primary rays share the camera origin, so instead of a world-space acceleration structure the
//! renderer projects every solid's bounding box to the screen once per frame, sorts the solids by
//! their distance to the camera and bins them into 8x8-pixel tiles. A pixel then only tests the
//! solids of its tile, nearest first, and stops as soon as the next solid's bounding box is farther
//! than the nearest hit so far. The floor (z = 0) is intersected analytically.

use crate::camera::Camera;
use crate::frame::Frame;
use crate::ray_table::{RayKey, ray_key, ray_table};
use crate::scene::{Scene, Solid};
use crate::shape::{Shape, intersect_cuboid};
use aprr_types::InstanceId;
use glam::Vec3;
use std::sync::Arc;

/// Tile edge in pixels.
const TILE: usize = 8;
/// Near plane used to clip bounding boxes before projection (m).
const NEAR: f32 = 0.01;
/// Direction of the key light (normalised in `shade`).
const LIGHT: Vec3 = Vec3::new(0.35, 0.55, 1.0);

/// A solid prepared for one frame: its bounding box relative to the camera origin.
#[derive(Clone, Copy, Debug)]
struct Prim {
    rmin: Vec3,
    rmax: Vec3,
    /// Distance from the camera origin to the bounding box: no hit on this solid is nearer (m).
    near: f32,
    /// Index into `scene.solids`.
    solid: u32,
    /// Whether the solid is a cylinder (the box test is only its bounding volume then).
    cylinder: bool,
    /// Inclusive pixel rectangle `[c0, r0, c1, r1]` the solid may cover.
    rect: [u16; 4],
}

/// Pixel counts of one instance in a view (for viewpoint coverage and occlusion statistics).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Coverage {
    /// Pixels where the instance is the first surface hit.
    pub visible: u32,
    /// Pixels the instance would cover with every other solid removed.
    pub unoccluded: u32,
    /// Pixels in the frame.
    pub total: u32,
}

impl Coverage {
    /// Fraction of the frame the instance covers (`visible / total`).
    pub fn fraction(&self) -> f32 {
        self.visible as f32 / self.total.max(1) as f32
    }

    /// Fraction of the instance's silhouette that is not hidden by other solids (1 when unseen).
    pub fn visible_fraction(&self) -> f32 {
        if self.unoccluded == 0 {
            1.0
        } else {
            self.visible as f32 / self.unoccluded as f32
        }
    }
}

/// A reusable renderer: holds the ray table of its camera shape (shared with every renderer of
/// that shape: `ray_table.rs`) and per-frame working buffers, so rendering allocates nothing
/// once warmed up for a resolution.
#[derive(Clone, Debug, Default)]
pub struct Renderer {
    key: RayKey,
    /// Unit camera-space ray directions, `[H, W]`.
    dirs: Arc<[Vec3]>,
    prims: Vec<Prim>,
    tile_start: Vec<u32>,
    tile_fill: Vec<u32>,
    tile_items: Vec<u32>,
    scratch: Vec<u32>,
}

/// The first surface a ray meets.
#[derive(Clone, Copy, Debug)]
struct Hit {
    t: f32,
    /// Solid index, `FLOOR_HIT` for the floor, `NO_HIT` when nothing was hit.
    solid: u32,
}

const FLOOR_HIT: u32 = u32::MAX - 1;
const NO_HIT: u32 = u32::MAX;

impl Renderer {
    /// A renderer with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Renders `scene` from `camera` into `frame` (resized if needed).
    pub fn render(&mut self, scene: &Scene, camera: &Camera, frame: &mut Frame) {
        self.render_frame(scene, camera, frame, true);
    }

    /// As [`Renderer::render`], leaving `frame.rgb` as it was: depth and instance ids are the
    /// same bit for bit, at the cost of the rays alone.
    pub fn render_without_rgb(&mut self, scene: &Scene, camera: &Camera, frame: &mut Frame) {
        self.render_frame(scene, camera, frame, false);
    }

    fn render_frame(&mut self, scene: &Scene, camera: &Camera, frame: &mut Frame, rgb: bool) {
        let (h, w) = (camera.height, camera.width);
        if frame.depth.height != h || frame.depth.width != w {
            *frame = Frame::new(h, w);
        }
        self.prepare(scene, camera, f32::INFINITY, None);
        self.bin_tiles(w, h);
        let tiles_x = w.div_ceil(TILE);
        for ty in 0..h.div_ceil(TILE) {
            for tx in 0..tiles_x {
                let tile = ty * tiles_x + tx;
                let (a, b) = (
                    self.tile_start[tile] as usize,
                    self.tile_start[tile + 1] as usize,
                );
                self.render_tile(scene, camera, frame, (tx, ty), a..b, rgb);
            }
        }
    }

    /// Pixel counts of instance `id` seen from `camera`: only the pixels of the instance's screen
    /// rectangle are traced.
    pub fn instance_coverage(
        &mut self,
        scene: &Scene,
        camera: &Camera,
        id: InstanceId,
    ) -> Coverage {
        let total = (camera.height * camera.width) as u32;
        // Nothing farther than the instance's farthest corner can hide it.
        let far = scene
            .solids_of(id)
            .map(|s| {
                let b = s.shape.aabb();
                (b.min - camera.origin)
                    .abs()
                    .max((b.max - camera.origin).abs())
                    .length()
            })
            .fold(0.0, f32::max);
        self.prepare(scene, camera, far, None);
        let Some(rect) = self.instance_rect(scene, id) else {
            return Coverage {
                visible: 0,
                unoccluded: 0,
                total,
            };
        };
        let mut list = std::mem::take(&mut self.scratch);
        list.clear();
        list.extend(
            (0..self.prims.len() as u32)
                .filter(|&i| rects_overlap(self.prims[i as usize].rect, rect)),
        );
        let own: Vec<u32> = list
            .iter()
            .copied()
            .filter(|&i| self.solid(scene, i).instance == id)
            .collect();
        let (mut visible, mut unoccluded) = (0, 0);
        for r in rect[1] as usize..=rect[3] as usize {
            for c in rect[0] as usize..=rect[2] as usize {
                let d = camera.to_world(self.dirs[r * camera.width + c]);
                let hit = self.trace(scene, camera.origin, d, &list);
                if hit.solid < FLOOR_HIT && scene.solids[hit.solid as usize].instance == id {
                    visible += 1;
                }
                if self.trace(scene, camera.origin, d, &own).solid < FLOOR_HIT {
                    unoccluded += 1;
                }
            }
        }
        self.scratch = list;
        Coverage {
            visible,
            unoccluded,
            total,
        }
    }

    /// Pixels instance `id` would cover from `camera` with every other solid removed (its
    /// silhouette), tracing only its own solids over its screen rectangle.
    pub fn silhouette(&mut self, scene: &Scene, camera: &Camera, id: InstanceId) -> u32 {
        self.prepare(scene, camera, f32::INFINITY, Some(id));
        let Some(rect) = self.instance_rect(scene, id) else {
            return 0;
        };
        let mut list = std::mem::take(&mut self.scratch);
        list.clear();
        list.extend(0..self.prims.len() as u32);
        let mut n = 0;
        for r in rect[1] as usize..=rect[3] as usize {
            for c in rect[0] as usize..=rect[2] as usize {
                let d = camera.to_world(self.dirs[r * camera.width + c]);
                n += u32::from(self.trace(scene, camera.origin, d, &list).solid < FLOOR_HIT);
            }
        }
        self.scratch = list;
        n
    }

    fn solid<'a>(&self, scene: &'a Scene, prim: u32) -> &'a Solid {
        &scene.solids[self.prims[prim as usize].solid as usize]
    }

    /// Union of the screen rectangles of the solids of `id`, if any is in view.
    fn instance_rect(&self, scene: &Scene, id: InstanceId) -> Option<[u16; 4]> {
        self.prims
            .iter()
            .filter(|p| scene.solids[p.solid as usize].instance == id)
            .map(|p| p.rect)
            .reduce(|a, b| {
                [
                    a[0].min(b[0]),
                    a[1].min(b[1]),
                    a[2].max(b[2]),
                    a[3].max(b[3]),
                ]
            })
    }

    /// Refreshes the ray table for the camera's resolution and builds the sorted, projected prims
    /// of the solids nearer than `max_near` (m).
    fn prepare(&mut self, scene: &Scene, camera: &Camera, max_near: f32, only: Option<InstanceId>) {
        let key = ray_key(camera);
        if self.key != key {
            self.key = key;
            self.dirs = ray_table(camera);
        }
        self.prims.clear();
        for (i, solid) in scene.solids.iter().enumerate() {
            if only.is_some_and(|id| id != solid.instance) {
                continue;
            }
            let b = solid.shape.aabb();
            let (rmin, rmax) = (b.min - camera.origin, b.max - camera.origin);
            let near = Vec3::ZERO.clamp(rmin, rmax).length();
            if near > max_near {
                continue;
            }
            if let Some(rect) = screen_rect(camera, b.min, b.max) {
                let cylinder = matches!(solid.shape, Shape::Cylinder(_));
                self.prims.push(Prim {
                    rmin,
                    rmax,
                    near,
                    solid: i as u32,
                    cylinder,
                    rect,
                });
            }
        }
        self.prims
            .sort_unstable_by(|a, b| a.near.total_cmp(&b.near).then(a.solid.cmp(&b.solid)));
    }

    /// Counting-sort of the prims into per-tile lists, each list nearest first.
    fn bin_tiles(&mut self, w: usize, h: usize) {
        let tiles_x = w.div_ceil(TILE);
        let n_tiles = tiles_x * h.div_ceil(TILE);
        self.tile_start.clear();
        self.tile_start.resize(n_tiles + 1, 0);
        for p in &self.prims {
            for_tiles(p.rect, tiles_x, |t| self.tile_start[t + 1] += 1);
        }
        for t in 0..n_tiles {
            self.tile_start[t + 1] += self.tile_start[t];
        }
        self.tile_fill.clear();
        self.tile_fill
            .extend_from_slice(&self.tile_start[..n_tiles]);
        self.tile_items.resize(self.tile_start[n_tiles] as usize, 0);
        for (i, p) in self.prims.iter().enumerate() {
            for_tiles(p.rect, tiles_x, |t| {
                self.tile_items[self.tile_fill[t] as usize] = i as u32;
                self.tile_fill[t] += 1;
            });
        }
    }

    fn render_tile(
        &self,
        scene: &Scene,
        camera: &Camera,
        frame: &mut Frame,
        (tx, ty): (usize, usize),
        items: std::ops::Range<usize>,
        rgb: bool,
    ) {
        let list = &self.tile_items[items];
        let w = camera.width;
        for r in ty * TILE..((ty + 1) * TILE).min(camera.height) {
            for c in tx * TILE..((tx + 1) * TILE).min(w) {
                let p = r * w + c;
                let dc = self.dirs[p];
                let d = camera.to_world(dc);
                let hit = self.trace(scene, camera.origin, d, list);
                if rgb {
                    self.write_pixel(scene, camera, frame, p, d, dc.z, hit);
                } else {
                    write_depth_and_id(scene, camera, frame, p, dc.z, hit);
                }
            }
        }
    }

    /// Nearest hit along `o + t d` among the prims `list` (sorted nearest first) and the floor.
    #[inline(always)]
    fn trace(&self, scene: &Scene, o: Vec3, d: Vec3, list: &[u32]) -> Hit {
        let mut best = if d.z < 0.0 {
            Hit {
                t: -o.z / d.z,
                solid: FLOOR_HIT,
            }
        } else {
            Hit {
                t: f32::INFINITY,
                solid: NO_HIT,
            }
        };
        let inv = d.recip();
        for &i in list {
            let p = &self.prims[i as usize];
            if p.near >= best.t {
                break;
            }
            let Some(mut t) = intersect_cuboid(p.rmin, p.rmax, inv) else {
                continue;
            };
            if p.cylinder {
                match scene.solids[p.solid as usize].shape.intersect(o, d, inv) {
                    Some(tc) => t = tc,
                    None => continue,
                }
            }
            if t < best.t {
                best = Hit { t, solid: p.solid };
            }
        }
        best
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn write_pixel(
        &self,
        scene: &Scene,
        camera: &Camera,
        frame: &mut Frame,
        p: usize,
        d: Vec3,
        dz: f32,
        hit: Hit,
    ) {
        write_depth_and_id(scene, camera, frame, p, dz, hit);
        if hit.solid == NO_HIT {
            frame.rgb.data[3 * p..3 * p + 3].copy_from_slice(&[0, 0, 0]);
            return;
        }
        let point = camera.origin + hit.t * d;
        let normal = if hit.solid == FLOOR_HIT {
            Vec3::Z
        } else {
            scene.solids[hit.solid as usize].shape.normal_at(point)
        };
        let rgb = shade(scene, frame.instances.data[p], point, normal, d);
        frame.rgb.data[3 * p..3 * p + 3].copy_from_slice(&rgb);
    }
}

/// The depth and instance id of pixel `p` (all [`Renderer::write_pixel`] writes but colour).
#[inline(always)]
fn write_depth_and_id(
    scene: &Scene,
    camera: &Camera,
    frame: &mut Frame,
    p: usize,
    dz: f32,
    hit: Hit,
) {
    let (depth, id) = match hit.solid {
        NO_HIT => (0.0, InstanceId::NONE),
        FLOOR_HIT => ((hit.t * dz).min(camera.max_depth), Scene::FLOOR),
        s => (
            (hit.t * dz).min(camera.max_depth),
            scene.solids[s as usize].instance,
        ),
    };
    frame.depth.data[p] = depth;
    frame.instances.data[p] = id;
}

/// Lambert shading with a key light and a head light, times a per-instance checker texture.
#[inline(always)]
fn shade(scene: &Scene, id: InstanceId, point: Vec3, normal: Vec3, d: Vec3) -> [u8; 3] {
    let inst = &scene.instances[id.0 as usize];
    let key = normal.dot(LIGHT.normalize()).max(0.0);
    let head = (-normal.dot(d)).max(0.0);
    // The checker runs over the two coordinates tangent to the face, so that the coordinate
    // along the normal (constant on the face, up to rounding) cannot flip it pixel by pixel.
    let f = inst.texture_freq;
    let (a, b) = if normal.z.abs() > 0.5 {
        (point.x, point.y)
    } else if normal.x.abs() > 0.5 {
        (point.y, point.z)
    } else {
        (point.x, point.z)
    };
    let checker = ((a * f).floor() + (b * f).floor()) as i32 & 1;
    let k = (0.25 + 0.45 * key + 0.3 * head) * if checker == 0 { 1.0 } else { 0.88 };
    inst.color.map(|ch| (ch as f32 * k).min(255.0) as u8)
}

fn rects_overlap(a: [u16; 4], b: [u16; 4]) -> bool {
    a[0] <= b[2] && b[0] <= a[2] && a[1] <= b[3] && b[1] <= a[3]
}

fn for_tiles(rect: [u16; 4], tiles_x: usize, mut f: impl FnMut(usize)) {
    let [c0, r0, c1, r1] = rect.map(|v| v as usize / TILE);
    for ty in r0..=r1 {
        for tx in c0..=c1 {
            f(ty * tiles_x + tx);
        }
    }
}

/// Conservative inclusive pixel rectangle `[c0, r0, c1, r1]` covered by the box `[min, max]`,
/// or `None` when it is entirely behind the near plane or off screen.
fn screen_rect(camera: &Camera, min: Vec3, max: Vec3) -> Option<[u16; 4]> {
    let corners: [Vec3; 8] = std::array::from_fn(|i| {
        camera.to_camera(Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        ))
    });
    let (mut lo, mut hi) = (
        (f32::INFINITY, f32::INFINITY),
        (f32::NEG_INFINITY, f32::NEG_INFINITY),
    );
    let mut add = |q: Vec3| {
        let (c, r) = camera.project_camera(q);
        lo = (lo.0.min(c), lo.1.min(r));
        hi = (hi.0.max(c), hi.1.max(r));
    };
    for q in corners.iter().filter(|q| q.z > NEAR) {
        add(*q);
    }
    // Where an edge crosses the near plane, its crossing point bounds the visible part.
    for a in 0..8 {
        for bit in [1, 2, 4] {
            let b = a | bit;
            if b == a {
                continue;
            }
            let (qa, qb) = (corners[a], corners[b]);
            if (qa.z > NEAR) != (qb.z > NEAR) {
                let s = (NEAR - qa.z) / (qb.z - qa.z);
                add(qa + (qb - qa) * s);
            }
        }
    }
    let (w, h) = (camera.width as f32, camera.height as f32);
    if !lo.0.is_finite() || hi.0 < 0.0 || hi.1 < 0.0 || lo.0 > w || lo.1 > h {
        return None;
    }
    let c0 = (lo.0.floor() - 1.0).clamp(0.0, w - 1.0) as u16;
    let r0 = (lo.1.floor() - 1.0).clamp(0.0, h - 1.0) as u16;
    let c1 = (hi.0.ceil() + 1.0).clamp(0.0, w - 1.0) as u16;
    let r1 = (hi.1.ceil() + 1.0).clamp(0.0, h - 1.0) as u16;
    Some([c0, r0, c1, r1])
}

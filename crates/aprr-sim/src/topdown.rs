//! Top-down pictures of a home: rooms, walls, receptacles, objects, navigable area, and markers
//! (viewpoints, start pose, trajectories) drawn over it. 20 pixels per metre by default.

use crate::home::Home;
use crate::scene::InstanceKind;
use crate::shape::Rect;
use aprr_types::{Pose2, RgbImage};
use glam::Vec2;

/// A top-down canvas over a home's footprint.
#[derive(Clone, Debug)]
pub struct TopDown {
    /// The picture, `[H, W, 3]`; image row 0 is the home's largest y.
    pub image: RgbImage,
    origin: Vec2,
    px_per_m: f32,
}

impl TopDown {
    /// Draws `home` at `px_per_m` pixels per metre.
    pub fn new(home: &Home, px_per_m: f32) -> Self {
        let bounds = home.plan.footprint.grown(0.5);
        let size = bounds.size() * px_per_m;
        let mut t = Self {
            image: RgbImage::new(size.y.ceil() as usize, size.x.ceil() as usize),
            origin: bounds.min,
            px_per_m,
        };
        t.image.data.fill(40);
        for room in &home.plan.rooms {
            let tint = match room.kind {
                crate::room::RoomKind::Living => [235, 225, 205],
                crate::room::RoomKind::Kitchen => [225, 235, 215],
                crate::room::RoomKind::Dining => [235, 220, 220],
                crate::room::RoomKind::Bedroom => [215, 225, 240],
                crate::room::RoomKind::Bathroom => [210, 235, 235],
                crate::room::RoomKind::Office => [230, 230, 210],
                crate::room::RoomKind::Hallway => [220, 220, 220],
            };
            t.fill_rect(room.rect, tint);
        }
        let g = &home.nav.geometry;
        for i in 0..g.len() {
            if !home.nav.blocked[i] && !home.nav.navigable[i] {
                let c = g.center(i / g.cols, i % g.cols);
                t.blend_point(c, [120, 120, 120], 0.25);
            }
        }
        for s in &home.scene.solids {
            let inst = &home.scene.instances[s.instance.0 as usize];
            let color = match inst.kind {
                InstanceKind::Wall => [60, 60, 60],
                _ => inst.color,
            };
            if !matches!(inst.kind, InstanceKind::Object(_)) {
                t.fill_rect(s.shape.footprint(), color);
            }
        }
        for o in &home.objects {
            let inst = &home.scene.instances[o.id.0 as usize];
            t.fill_rect(o.footprint.grown(0.03), [20, 20, 20]);
            t.fill_rect(o.footprint, inst.color);
        }
        t
    }

    /// Pixel of world point `p`.
    pub fn to_pixel(&self, p: Vec2) -> (i64, i64) {
        let q = (p - self.origin) * self.px_per_m;
        (
            q.x.floor() as i64,
            self.image.height as i64 - 1 - q.y.floor() as i64,
        )
    }

    fn put(&mut self, (x, y): (i64, i64), c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.image.width && (y as usize) < self.image.height {
            let i = 3 * (y as usize * self.image.width + x as usize);
            self.image.data[i..i + 3].copy_from_slice(&c);
        }
    }

    fn blend_point(&mut self, p: Vec2, c: [u8; 3], a: f32) {
        let (x, y) = self.to_pixel(p);
        if x >= 0 && y >= 0 && (x as usize) < self.image.width && (y as usize) < self.image.height {
            let i = 3 * (y as usize * self.image.width + x as usize);
            for (px, ch) in self.image.data[i..i + 3].iter_mut().zip(c) {
                *px = (*px as f32 * (1.0 - a) + ch as f32 * a) as u8;
            }
        }
    }

    /// Fills a world rectangle.
    pub fn fill_rect(&mut self, r: Rect, c: [u8; 3]) {
        let (x0, y1) = self.to_pixel(r.min);
        let (x1, y0) = self.to_pixel(r.max);
        for y in y0..=y1 {
            for x in x0..=x1 {
                self.put((x, y), c);
            }
        }
    }

    /// A filled disc of `radius_px` pixels at world point `p`.
    pub fn dot(&mut self, p: Vec2, radius_px: i64, c: [u8; 3]) {
        let (cx, cy) = self.to_pixel(p);
        for dy in -radius_px..=radius_px {
            for dx in -radius_px..=radius_px {
                if dx * dx + dy * dy <= radius_px * radius_px {
                    self.put((cx + dx, cy + dy), c);
                }
            }
        }
    }

    /// A line between world points.
    pub fn line(&mut self, a: Vec2, b: Vec2, c: [u8; 3]) {
        let n = ((b - a).length() * self.px_per_m * 2.0).ceil().max(1.0) as usize;
        for k in 0..=n {
            let p = a + (b - a) * (k as f32 / n as f32);
            self.put(self.to_pixel(p), c);
        }
    }

    /// A pose marker: a disc with a heading tick.
    pub fn pose(&mut self, pose: Pose2, c: [u8; 3]) {
        let p = Vec2::new(pose.x, pose.y);
        self.dot(p, (0.2 * self.px_per_m) as i64, c);
        self.line(p, p + Vec2::from_angle(pose.yaw) * 0.5, [0, 0, 0]);
    }
}

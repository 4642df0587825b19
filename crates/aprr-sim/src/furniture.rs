//! Receptacle models: the solids and support surfaces of each of the 21 OVMM receptacle
//! categories at realistic sizes (tables 0.75 m, counters 0.9 m, shelves with 3-4 levels, ...).
//!
//! A model is built in a local frame: `u` runs along the piece's width, `v` from its back (v = 0,
//! against the wall for wall pieces) to its front, `z` up. Rotations are multiples of 90 deg, so
//! every box stays axis-aligned in the world.

use crate::room::RoomKind;
use crate::shape::{Cuboid, Cylinder, Rect, Shape};
use aprr_types::ReceptacleCategory;
use glam::{Vec2, Vec3};
use rand::Rng;

/// The direction a piece's front faces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Facing {
    /// Front towards +x.
    PosX,
    /// Front towards -x.
    NegX,
    /// Front towards +y.
    PosY,
    /// Front towards -y.
    NegY,
}

impl Facing {
    /// All four facings.
    pub const ALL: [Facing; 4] = [Facing::PosX, Facing::NegX, Facing::PosY, Facing::NegY];

    /// World size of a footprint `width` x `depth` (m) with this facing.
    pub fn footprint_size(self, width: f32, depth: f32) -> Vec2 {
        match self {
            Facing::PosY | Facing::NegY => Vec2::new(width, depth),
            Facing::PosX | Facing::NegX => Vec2::new(depth, width),
        }
    }

    /// Unit vector of the facing.
    pub fn dir(self) -> Vec2 {
        match self {
            Facing::PosX => Vec2::X,
            Facing::NegX => Vec2::NEG_X,
            Facing::PosY => Vec2::Y,
            Facing::NegY => Vec2::NEG_Y,
        }
    }
}

/// Where a piece stands: its world footprint and facing.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// World footprint (m).
    pub rect: Rect,
    /// Direction the front faces.
    pub facing: Facing,
}

impl Placement {
    /// World rectangle of the local rectangle `[u0, u1] x [v0, v1]` (m).
    pub fn local_rect(&self, u0: f32, u1: f32, v0: f32, v1: f32) -> Rect {
        let r = &self.rect;
        let (a, b) = match self.facing {
            Facing::PosY => (
                Vec2::new(r.min.x + u0, r.min.y + v0),
                Vec2::new(r.min.x + u1, r.min.y + v1),
            ),
            Facing::NegY => (
                Vec2::new(r.min.x + u0, r.max.y - v1),
                Vec2::new(r.min.x + u1, r.max.y - v0),
            ),
            Facing::PosX => (
                Vec2::new(r.min.x + v0, r.min.y + u0),
                Vec2::new(r.min.x + v1, r.min.y + u1),
            ),
            Facing::NegX => (
                Vec2::new(r.max.x - v1, r.min.y + u0),
                Vec2::new(r.max.x - v0, r.min.y + u1),
            ),
        };
        Rect::new(a.min(b), a.max(b))
    }

    /// World box of the local box `[u0, u1] x [v0, v1] x [z0, z1]` (m).
    pub fn local_box(&self, u: (f32, f32), v: (f32, f32), z: (f32, f32)) -> Shape {
        Shape::Cuboid(Cuboid::on_rect(
            self.local_rect(u.0, u.1, v.0, v.1),
            z.0,
            z.1,
        ))
    }
}

/// A horizontal surface small objects can rest on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// Usable area (m).
    pub rect: Rect,
    /// Height of the surface (m).
    pub z: f32,
    /// Free height above it, to the next shelf board (m; large when open).
    pub clearance: f32,
}

/// The solids and surfaces of one receptacle.
#[derive(Clone, Debug, Default)]
pub struct ReceptacleModel {
    /// Solids (m).
    pub parts: Vec<Shape>,
    /// Support surfaces.
    pub surfaces: Vec<Surface>,
}

/// Width along the front, depth, height (m) of the piece in this kind of room.
pub fn sample_dims(cat: ReceptacleCategory, room: RoomKind, rng: &mut impl Rng) -> Vec3 {
    let mut r = |lo: f32, hi: f32| rng.random_range(lo..=hi);
    let (w, d, h) = match (cat.name(), room) {
        ("table", RoomKind::Living) => (r(0.9, 1.3), r(0.5, 0.7), r(0.42, 0.48)),
        ("table", RoomKind::Office | RoomKind::Bedroom) => {
            (r(1.1, 1.5), r(0.6, 0.75), r(0.73, 0.76))
        }
        ("table", _) => (r(1.2, 1.8), r(0.8, 1.0), r(0.73, 0.77)),
        ("stand", RoomKind::Living) => (r(1.2, 1.8), r(0.4, 0.45), r(0.5, 0.6)),
        ("stand", _) => (r(0.45, 0.6), r(0.38, 0.45), r(0.5, 0.65)),
        ("counter", _) => (r(1.8, 3.2), 0.6, r(0.88, 0.92)),
        ("shelves", _) => (r(0.8, 1.2), r(0.3, 0.4), r(1.1, 1.6)),
        ("cabinet", _) => (r(0.6, 1.2), r(0.45, 0.6), r(0.8, 1.0)),
        ("chest_of_drawers", _) => (r(0.8, 1.2), r(0.45, 0.55), r(0.8, 1.1)),
        ("couch", _) => (r(1.8, 2.4), r(0.85, 1.0), 0.85),
        ("bed", _) => (r(1.4, 1.8), r(1.9, 2.1), r(0.5, 0.6)),
        ("bathtub", _) => (r(1.5, 1.7), r(0.7, 0.8), r(0.5, 0.58)),
        ("toilet", _) => (0.4, r(0.6, 0.7), 0.8),
        ("sink", _) => (r(0.6, 0.9), r(0.45, 0.55), r(0.82, 0.88)),
        ("stool", _) => (0.4, 0.4, r(0.62, 0.7)),
        ("chair", _) => (0.45, 0.45, r(0.85, 0.95)),
        ("bench", _) => (r(1.0, 1.6), r(0.38, 0.45), r(0.43, 0.47)),
        ("filing_cabinet", _) => (r(0.4, 0.5), r(0.55, 0.65), r(0.7, 1.3)),
        ("hamper", _) => (r(0.4, 0.5), r(0.4, 0.5), r(0.55, 0.65)),
        ("serving_cart", _) => (r(0.7, 0.9), r(0.42, 0.5), r(0.8, 0.9)),
        ("shoe_rack", _) => (r(0.6, 1.0), r(0.28, 0.34), r(0.45, 0.6)),
        ("trunk", _) => (r(0.8, 1.0), r(0.45, 0.5), r(0.45, 0.5)),
        ("wardrobe", _) => (r(1.0, 1.8), r(0.55, 0.62), r(1.9, 2.1)),
        ("washer_dryer", _) => (0.6, 0.62, r(0.84, 0.88)),
        _ => (r(0.6, 1.0), r(0.4, 0.6), r(0.6, 0.9)),
    };
    Vec3::new(w, d, h)
}

/// Builds the model of `cat` with size `dims` (width, depth, height; m) at `p`.
pub fn build_receptacle(
    cat: ReceptacleCategory,
    p: &Placement,
    dims: Vec3,
    rng: &mut impl Rng,
) -> ReceptacleModel {
    let (w, d, h) = (dims.x, dims.y, dims.z);
    let mut m = ReceptacleModel::default();
    match cat.name() {
        "table" | "bench" => {
            slab_on_legs(&mut m, p, w, d, h, 0.04);
        }
        "serving_cart" => {
            slab_on_legs(&mut m, p, w, d, h, 0.03);
            m.parts.push(p.local_box((0.0, w), (0.0, d), (0.28, 0.31)));
            m.surfaces.push(surface(p, w, d, 0.31, h - 0.03 - 0.31));
        }
        "shelves" | "shoe_rack" => {
            let levels = if cat.name() == "shelves" {
                rng.random_range(3..=4)
            } else {
                rng.random_range(2..=3)
            };
            shelving(&mut m, p, w, d, h, levels);
        }
        "couch" => {
            let (arm, back, seat) = (0.15, 0.22, 0.42);
            m.parts.push(p.local_box((0.0, w), (0.0, d), (0.0, seat)));
            m.parts.push(p.local_box((0.0, w), (0.0, back), (seat, h)));
            m.parts
                .push(p.local_box((0.0, arm), (back, d), (seat, 0.62)));
            m.parts
                .push(p.local_box((w - arm, w), (back, d), (seat, 0.62)));
            m.surfaces.push(Surface {
                rect: p.local_rect(arm, w - arm, back, d),
                z: seat,
                clearance: 1.0,
            });
        }
        "bed" => {
            m.parts.push(p.local_box((0.0, w), (0.08, d), (0.0, h)));
            m.parts.push(p.local_box((0.0, w), (0.0, 0.08), (0.0, 1.0)));
            m.surfaces.push(Surface {
                rect: p.local_rect(0.0, w, 0.3, d),
                z: h,
                clearance: 1.0,
            });
        }
        "bathtub" => {
            let t = 0.08;
            m.parts.push(p.local_box((0.0, w), (0.0, d), (0.0, 0.15)));
            m.parts.push(p.local_box((0.0, w), (0.0, t), (0.15, h)));
            m.parts.push(p.local_box((0.0, w), (d - t, d), (0.15, h)));
            m.parts.push(p.local_box((0.0, t), (t, d - t), (0.15, h)));
            m.parts.push(p.local_box((w - t, w), (t, d - t), (0.15, h)));
            m.surfaces.push(Surface {
                rect: p.local_rect(t, w - t, t, d - t),
                z: 0.15,
                clearance: 1.0,
            });
        }
        "toilet" => {
            m.parts
                .push(p.local_box((0.02, w - 0.02), (0.18, d), (0.0, 0.42)));
            m.parts.push(p.local_box((0.0, w), (0.0, 0.2), (0.0, h)));
            m.surfaces.push(Surface {
                rect: p.local_rect(0.0, w, 0.0, 0.2),
                z: h,
                clearance: 1.0,
            });
        }
        "chair" => {
            let seat = 0.45;
            legs(&mut m, p, w, d, seat - 0.04);
            m.parts
                .push(p.local_box((0.0, w), (0.0, d), (seat - 0.04, seat)));
            m.parts.push(p.local_box((0.0, w), (0.0, 0.05), (seat, h)));
            m.surfaces.push(Surface {
                rect: p.local_rect(0.0, w, 0.05, d),
                z: seat,
                clearance: 1.0,
            });
        }
        "stool" | "hamper" => {
            let c = p.rect.center();
            let r = 0.5 * w.min(d);
            let body = if cat.name() == "stool" { 0.6 * r } else { r };
            m.parts.push(Shape::Cylinder(Cylinder {
                center: c,
                radius: body,
                z0: 0.0,
                z1: h - 0.04,
            }));
            m.parts.push(Shape::Cylinder(Cylinder {
                center: c,
                radius: r,
                z0: h - 0.04,
                z1: h,
            }));
            let s = r * std::f32::consts::FRAC_1_SQRT_2;
            m.surfaces.push(Surface {
                rect: Rect::from_center(c, Vec2::splat(2.0 * s)),
                z: h,
                clearance: 1.0,
            });
        }
        "wardrobe" => {
            // Too tall for anything on top to be seen from the 1.31 m camera: no surfaces.
            m.parts.push(p.local_box((0.0, w), (0.0, d), (0.0, h)));
        }
        _ => {
            // Closed box pieces with a usable top: counter, cabinet, chest of drawers, filing
            // cabinet, sink, stand, trunk, washer-dryer.
            m.parts.push(p.local_box((0.0, w), (0.0, d), (0.0, h)));
            m.surfaces.push(surface(p, w, d, h, 1.0));
        }
    }
    m
}

fn surface(p: &Placement, w: f32, d: f32, z: f32, clearance: f32) -> Surface {
    Surface {
        rect: p.local_rect(0.0, w, 0.0, d),
        z,
        clearance,
    }
}

fn legs(m: &mut ReceptacleModel, p: &Placement, w: f32, d: f32, top: f32) {
    let s = 0.05;
    for (u, v) in [(0.0, 0.0), (w - s, 0.0), (0.0, d - s), (w - s, d - s)] {
        m.parts
            .push(p.local_box((u, u + s), (v, v + s), (0.0, top)));
    }
}

fn slab_on_legs(m: &mut ReceptacleModel, p: &Placement, w: f32, d: f32, h: f32, thick: f32) {
    legs(m, p, w, d, h - thick);
    m.parts
        .push(p.local_box((0.0, w), (0.0, d), (h - thick, h)));
    m.surfaces.push(surface(p, w, d, h, 1.0));
}

/// Open shelving: two side panels, a back panel and `levels` boards (the lowest 5 cm above the
/// floor, the highest at the top).
fn shelving(m: &mut ReceptacleModel, p: &Placement, w: f32, d: f32, h: f32, levels: usize) {
    let (t, side) = (0.02, 0.02);
    m.parts.push(p.local_box((0.0, side), (0.0, d), (0.0, h)));
    m.parts.push(p.local_box((w - side, w), (0.0, d), (0.0, h)));
    m.parts
        .push(p.local_box((side, w - side), (0.0, 0.015), (0.0, h)));
    let step = (h - 0.05) / (levels - 1) as f32;
    for k in 0..levels {
        let z = 0.05 + k as f32 * step;
        m.parts
            .push(p.local_box((side, w - side), (0.015, d), (z - t, z)));
        let clearance = if k + 1 < levels { step - t } else { 1.0 };
        m.surfaces.push(Surface {
            rect: p.local_rect(side, w - side, 0.015, d),
            z,
            clearance,
        });
    }
}

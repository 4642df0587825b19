//! The solids scenes are made of: axis-aligned cuboids and vertical cylinders (TASK.md section 3).
//! Units: metres, world frame with z up and the floor at z = 0.

use glam::{Vec2, Vec3};

/// An axis-aligned box, `min` < `max` componentwise (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cuboid {
    /// Lower corner (m).
    pub min: Vec3,
    /// Upper corner (m).
    pub max: Vec3,
}

/// A cylinder with a vertical axis (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cylinder {
    /// Axis position in the floor plane (m).
    pub center: Vec2,
    /// Radius (m).
    pub radius: f32,
    /// Bottom height (m).
    pub z0: f32,
    /// Top height (m).
    pub z1: f32,
}

/// One solid of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// An axis-aligned box.
    Cuboid(Cuboid),
    /// A vertical cylinder.
    Cylinder(Cylinder),
}

/// A 2D axis-aligned rectangle in the floor plane (m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    /// Lower corner (m).
    pub min: Vec2,
    /// Upper corner (m).
    pub max: Vec2,
}

impl Cuboid {
    /// A box from its two corners (m).
    pub fn new(min: Vec3, max: Vec3) -> Self {
        Self { min, max }
    }

    /// A box standing on `rect` from height `z0` to `z1` (m).
    pub fn on_rect(rect: Rect, z0: f32, z1: f32) -> Self {
        Self::new(rect.min.extend(z0), rect.max.extend(z1))
    }
}

impl Rect {
    /// A rectangle from its two corners (m).
    pub fn new(min: Vec2, max: Vec2) -> Self {
        Self { min, max }
    }

    /// A rectangle from its centre and full size (m).
    pub fn from_center(center: Vec2, size: Vec2) -> Self {
        Self::new(center - size * 0.5, center + size * 0.5)
    }

    /// Width (x extent) and depth (y extent), m.
    pub fn size(&self) -> Vec2 {
        self.max - self.min
    }

    /// Centre point (m).
    pub fn center(&self) -> Vec2 {
        (self.min + self.max) * 0.5
    }

    /// Area (m^2).
    pub fn area(&self) -> f32 {
        let s = self.size();
        s.x * s.y
    }

    /// The rectangle grown by `d` on every side (shrunk when `d` < 0).
    pub fn grown(&self, d: f32) -> Rect {
        Rect::new(self.min - Vec2::splat(d), self.max + Vec2::splat(d))
    }

    /// Whether the interiors of the two rectangles overlap.
    pub fn overlaps(&self, o: &Rect) -> bool {
        self.min.x < o.max.x && o.min.x < self.max.x && self.min.y < o.max.y && o.min.y < self.max.y
    }

    /// Whether `o` lies entirely inside this rectangle.
    pub fn contains_rect(&self, o: &Rect) -> bool {
        o.min.x >= self.min.x
            && o.min.y >= self.min.y
            && o.max.x <= self.max.x
            && o.max.y <= self.max.y
    }

    /// Whether point `p` lies inside (boundary included).
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.y >= self.min.y && p.x <= self.max.x && p.y <= self.max.y
    }

    /// Euclidean distance from `p` to the rectangle (0 inside), m.
    pub fn distance_to(&self, p: Vec2) -> f32 {
        (p.clamp(self.min, self.max) - p).length()
    }
}

impl Shape {
    /// Axis-aligned bounding box of the solid (m).
    pub fn aabb(&self) -> Cuboid {
        match *self {
            Shape::Cuboid(b) => b,
            Shape::Cylinder(c) => Cuboid::new(
                (c.center - Vec2::splat(c.radius)).extend(c.z0),
                (c.center + Vec2::splat(c.radius)).extend(c.z1),
            ),
        }
    }

    /// Footprint of the solid's bounding box in the floor plane (m).
    pub fn footprint(&self) -> Rect {
        let b = self.aabb();
        Rect::new(b.min.truncate(), b.max.truncate())
    }

    /// Whether the solid's floor-plane footprint covers the point `p` (m).
    pub fn covers_xy(&self, p: Vec2) -> bool {
        match *self {
            Shape::Cuboid(b) => Rect::new(b.min.truncate(), b.max.truncate()).contains(p),
            Shape::Cylinder(c) => (p - c.center).length_squared() <= c.radius * c.radius,
        }
    }

    /// Ray parameter `t > 0` of the first intersection of the ray `o + t d` with the solid, if any.
    /// `inv` is the componentwise inverse of `d`. Rays starting inside a solid report no hit.
    #[inline]
    pub fn intersect(&self, o: Vec3, d: Vec3, inv: Vec3) -> Option<f32> {
        match self {
            Shape::Cuboid(b) => intersect_cuboid(b.min - o, b.max - o, inv),
            Shape::Cylinder(c) => intersect_cylinder(c, o, d),
        }
    }

    /// Outward unit normal of the solid's surface at the surface point `p`.
    pub fn normal_at(&self, p: Vec3) -> Vec3 {
        match self {
            Shape::Cuboid(b) => cuboid_normal(b, p),
            Shape::Cylinder(c) => {
                let eps = 1e-3;
                if (p.z - c.z1).abs() < eps {
                    Vec3::Z
                } else if (p.z - c.z0).abs() < eps {
                    Vec3::NEG_Z
                } else {
                    (p.truncate() - c.center).normalize_or_zero().extend(0.0)
                }
            }
        }
    }
}

/// Slab test on a box given relative to the ray origin (`rmin = min - o`, `rmax = max - o`).
#[inline(always)]
pub fn intersect_cuboid(rmin: Vec3, rmax: Vec3, inv: Vec3) -> Option<f32> {
    let t1 = rmin * inv;
    let t2 = rmax * inv;
    let tmin = t1.min(t2).max_element();
    let tmax = t1.max(t2).min_element();
    (tmax >= tmin && tmin > 0.0).then_some(tmin)
}

fn cuboid_normal(b: &Cuboid, p: Vec3) -> Vec3 {
    // The face whose plane is nearest to the point is the face that was hit.
    let faces = [
        ((p.x - b.min.x).abs(), Vec3::NEG_X),
        ((p.x - b.max.x).abs(), Vec3::X),
        ((p.y - b.min.y).abs(), Vec3::NEG_Y),
        ((p.y - b.max.y).abs(), Vec3::Y),
        ((p.z - b.min.z).abs(), Vec3::NEG_Z),
        ((p.z - b.max.z).abs(), Vec3::Z),
    ];
    let mut best = faces[0];
    for f in faces {
        if f.0 < best.0 {
            best = f;
        }
    }
    best.1
}

/// First intersection of a ray with a vertical cylinder (side or caps).
#[inline]
pub fn intersect_cylinder(c: &Cylinder, o: Vec3, d: Vec3) -> Option<f32> {
    let oc = o.truncate() - c.center;
    let dxy = d.truncate();
    let r2 = c.radius * c.radius;
    let mut best = f32::INFINITY;
    // Side: |oc + t dxy|^2 = r^2, the nearer root, with z inside [z0, z1].
    let a = dxy.length_squared();
    if a > 1e-12 {
        let b = oc.dot(dxy);
        let cc = oc.length_squared() - r2;
        let disc = b * b - a * cc;
        if disc >= 0.0 {
            let t = (-b - disc.sqrt()) / a;
            let z = o.z + t * d.z;
            if t > 0.0 && z >= c.z0 && z <= c.z1 {
                best = t;
            }
        }
    }
    // Caps: the plane z = z1 (seen from above) or z = z0 (seen from below).
    if d.z.abs() > 1e-12 {
        for z in [c.z0, c.z1] {
            let t = (z - o.z) / d.z;
            if t > 0.0 && t < best && (oc + t * dxy).length_squared() <= r2 {
                best = t;
            }
        }
    }
    best.is_finite().then_some(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_hits_box_face_at_known_distance() {
        let b = Shape::Cuboid(Cuboid::new(
            Vec3::new(2.0, -1.0, 0.0),
            Vec3::new(3.0, 1.0, 2.0),
        ));
        let (o, d) = (Vec3::new(0.0, 0.0, 1.0), Vec3::X);
        let t = b.intersect(o, d, d.recip()).unwrap();
        assert!((t - 2.0).abs() < 1e-6);
        assert_eq!(b.normal_at(o + t * d), Vec3::NEG_X);
        assert!(b.intersect(o, -d, (-d).recip()).is_none());
    }

    #[test]
    fn ray_hits_cylinder_side_and_cap() {
        let c = Shape::Cylinder(Cylinder {
            center: Vec2::new(2.0, 0.0),
            radius: 0.5,
            z0: 0.0,
            z1: 1.0,
        });
        let (o, d) = (Vec3::new(0.0, 0.0, 0.5), Vec3::X);
        assert!((c.intersect(o, d, d.recip()).unwrap() - 1.5).abs() < 1e-6);
        let down = Vec3::NEG_Z;
        let t = c
            .intersect(Vec3::new(2.0, 0.0, 3.0), down, down.recip())
            .unwrap();
        assert!((t - 2.0).abs() < 1e-6);
    }
}

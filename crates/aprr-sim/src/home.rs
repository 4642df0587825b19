//! A home: floor plan, scene, receptacles, objects, their viewpoints and the navigable grid.

use crate::floor_plan::FloorPlan;
use crate::furniture::Surface;
use crate::nav_grid::NavGrid;
use crate::scene::Scene;
use crate::shape::Rect;
use aprr_types::{Goal, HomeIndex, InstanceId, ObjectCategory, ReceptacleCategory, Split};
use glam::{Vec2, Vec3};

/// Version of the home generator: home k of a split is a pure function of (split, k, this).
pub const GENERATOR_VERSION: u32 = 1;

/// A placed receptacle.
#[derive(Clone, Debug)]
pub struct Receptacle {
    /// Its instance.
    pub id: InstanceId,
    /// OVMM receptacle category.
    pub category: ReceptacleCategory,
    /// Index of its room.
    pub room: usize,
    /// Footprint (m).
    pub footprint: Rect,
    /// Support surfaces.
    pub surfaces: Vec<Surface>,
}

/// A small object resting on a receptacle surface.
#[derive(Clone, Debug)]
pub struct PlacedObject {
    /// Its instance.
    pub id: InstanceId,
    /// OVMM object category.
    pub category: ObjectCategory,
    /// Index of the receptacle it rests on.
    pub receptacle: usize,
    /// Index of the surface of that receptacle.
    pub surface: usize,
    /// Centre of its bounding box (m).
    pub center: Vec3,
    /// Footprint (m).
    pub footprint: Rect,
    /// Height (m).
    pub height: f32,
}

/// A pose from which an object can be picked up (OVMM): navigable, within 1 m, the object
/// covering at least 0.001 of a 160x120 frame when facing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewpoint {
    /// Position (m).
    pub position: Vec2,
    /// Yaw facing the object, theta_v (rad).
    pub yaw: f32,
    /// Fraction of the 160x120 frame the object covers from here.
    pub coverage: f32,
    /// Fraction of the object's silhouette not hidden by other solids from here.
    pub visible_fraction: f32,
}

/// A generated (or hand-built) home.
#[derive(Clone, Debug)]
pub struct Home {
    /// Split it belongs to.
    pub split: Split,
    /// Index inside the split.
    pub index: HomeIndex,
    /// Seed it was generated from (after rejected attempts).
    pub seed: u64,
    /// Rooms, doors and walls.
    pub plan: FloorPlan,
    /// Everything the renderer draws.
    pub scene: Scene,
    /// Receptacles.
    pub receptacles: Vec<Receptacle>,
    /// Small objects.
    pub objects: Vec<PlacedObject>,
    /// Viewpoints of each object (same order as `objects`), empty when it cannot be picked up.
    pub viewpoints: Vec<Vec<Viewpoint>>,
    /// Navigable grid for the collision radius.
    pub nav: NavGrid,
    /// Component label of the main navigable region (every room opens onto it).
    pub main_component: u32,
}

impl Home {
    /// Floor area inside the outer walls (m^2).
    pub fn area_m2(&self) -> f32 {
        self.plan.footprint.area()
    }

    /// Indices of the objects that are candidates of `goal`: of the goal's object category, on a
    /// receptacle of its start category, with at least one viewpoint (OVMM).
    pub fn candidates(&self, goal: &Goal) -> Vec<usize> {
        (0..self.objects.len())
            .filter(|&i| {
                let o = &self.objects[i];
                o.category == goal.object
                    && self.receptacles[o.receptacle].category == goal.start_receptacle
                    && !self.viewpoints[i].is_empty()
            })
            .collect()
    }

    /// Receptacle categories present in the home, sorted.
    pub fn receptacle_categories(&self) -> Vec<ReceptacleCategory> {
        let mut c: Vec<_> = self.receptacles.iter().map(|r| r.category).collect();
        c.sort();
        c.dedup();
        c
    }

    /// Bytes of the home's large buffers (scene, grid, viewpoints).
    pub fn memory_bytes(&self) -> usize {
        self.nav.memory_bytes()
            + self.scene.solids.len() * size_of::<crate::scene::Solid>()
            + self.scene.instances.len() * size_of::<crate::scene::Instance>()
            + self
                .viewpoints
                .iter()
                .map(|v| v.len() * size_of::<Viewpoint>())
                .sum::<usize>()
    }
}

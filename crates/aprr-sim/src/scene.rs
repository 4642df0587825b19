//! A scene: the solids to ray-cast and the instance table that gives each solid its meaning.
//! The floor is the plane z = 0 and is always instance [`Scene::FLOOR`].

use crate::shape::Shape;
use aprr_types::{InstanceId, ObjectCategory, ReceptacleCategory};

/// What an instance is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InstanceKind {
    /// The floor plane.
    Floor,
    /// A wall segment.
    Wall,
    /// A piece of furniture an object can rest on (OVMM receptacle).
    Receptacle(ReceptacleCategory),
    /// A small pickable object (OVMM object).
    Object(ObjectCategory),
}

/// One instance: its kind and base colour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance {
    /// What it is.
    pub kind: InstanceKind,
    /// Base colour (sRGB u8) before shading and texture.
    pub color: [u8; 3],
    /// Per-instance texture frequency, cycles per metre (texture variation between instances).
    pub texture_freq: f32,
}

/// One solid, belonging to one instance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Solid {
    /// Geometry (m).
    pub shape: Shape,
    /// Owning instance.
    pub instance: InstanceId,
}

/// A set of solids with their instance table; `instances[id]` describes instance `id`
/// (index 0 is [`InstanceId::NONE`] and has no solids).
#[derive(Clone, Debug)]
pub struct Scene {
    /// All solids (m).
    pub solids: Vec<Solid>,
    /// Instance table indexed by `InstanceId.0`.
    pub instances: Vec<Instance>,
    /// The scene's identity: the seed of the home it belongs to (0 for hand-made scenes); seeds
    /// its appearance and the simulated detector's persistent per-instance errors.
    pub seed: u64,
}

impl Default for Scene {
    fn default() -> Self {
        Self::new()
    }
}

impl Scene {
    /// The floor plane's instance id.
    pub const FLOOR: InstanceId = InstanceId(1);

    /// An empty scene holding only the floor.
    pub fn new() -> Self {
        let none = Instance {
            kind: InstanceKind::Floor,
            color: [0, 0, 0],
            texture_freq: 0.0,
        };
        let floor = Instance {
            kind: InstanceKind::Floor,
            color: [150, 130, 105],
            texture_freq: 2.0,
        };
        Self {
            solids: Vec::new(),
            instances: vec![none, floor],
            seed: 0,
        }
    }

    /// Registers a new instance and returns its id.
    pub fn add_instance(&mut self, instance: Instance) -> InstanceId {
        self.instances.push(instance);
        InstanceId(self.instances.len() as u32 - 1)
    }

    /// Adds a solid to an existing instance.
    pub fn add_solid(&mut self, instance: InstanceId, shape: Shape) {
        self.solids.push(Solid { shape, instance });
    }

    /// The instance record of `id`, if it exists.
    pub fn instance(&self, id: InstanceId) -> Option<&Instance> {
        self.instances.get(id.0 as usize)
    }

    /// Iterator over the solids of one instance.
    pub fn solids_of(&self, id: InstanceId) -> impl Iterator<Item = &Solid> {
        self.solids.iter().filter(move |s| s.instance == id)
    }
}

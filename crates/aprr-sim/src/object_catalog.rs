//! The small-object catalogue: which OVMM object categories the built-in homes use, their shapes
//! and sizes (5-30 cm, TASK.md section 3) and the rooms they are most often found in.

use crate::room::RoomKind;
use aprr_types::ObjectCategory;

/// Primitive used for an object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ObjectShape {
    /// A vertical cylinder: size is (diameter, diameter, height).
    Cylinder,
    /// A box: size is (x, y, height).
    Box,
}

/// One catalogue entry.
#[derive(Clone, Copy, Debug)]
pub struct ObjectSpec {
    /// OVMM category name.
    pub name: &'static str,
    /// Primitive.
    pub shape: ObjectShape,
    /// Nominal size (m): width, depth, height; each drawn within +-15%, the largest side kept in 5-30 cm.
    pub size: [f32; 3],
    /// Rooms where the object is three times as likely.
    pub rooms: &'static [RoomKind],
}

use ObjectShape::{Box as B, Cylinder as C};
use RoomKind::*;

/// The catalogue (40 OVMM categories).
pub const OBJECT_CATALOG: &[ObjectSpec] = &[
    ObjectSpec {
        name: "cup",
        shape: C,
        size: [0.08, 0.08, 0.10],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "bowl",
        shape: C,
        size: [0.16, 0.16, 0.07],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "bottle",
        shape: C,
        size: [0.07, 0.07, 0.25],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "can",
        shape: C,
        size: [0.066, 0.066, 0.12],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "glass",
        shape: C,
        size: [0.07, 0.07, 0.13],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "jug",
        shape: C,
        size: [0.12, 0.12, 0.22],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "kettle",
        shape: C,
        size: [0.16, 0.16, 0.2],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "teapot",
        shape: C,
        size: [0.15, 0.15, 0.15],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "pitcher",
        shape: C,
        size: [0.12, 0.12, 0.22],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "plate",
        shape: C,
        size: [0.24, 0.24, 0.025],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "apple",
        shape: C,
        size: [0.08, 0.08, 0.08],
        rooms: &[Kitchen, Dining],
    },
    ObjectSpec {
        name: "tomato",
        shape: C,
        size: [0.07, 0.07, 0.06],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "potato",
        shape: B,
        size: [0.09, 0.06, 0.055],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "bread",
        shape: B,
        size: [0.25, 0.12, 0.1],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "canister",
        shape: C,
        size: [0.11, 0.11, 0.18],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "casserole",
        shape: C,
        size: [0.24, 0.24, 0.12],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "spatula",
        shape: B,
        size: [0.28, 0.07, 0.02],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "lunch_box",
        shape: B,
        size: [0.22, 0.15, 0.08],
        rooms: &[Kitchen],
    },
    ObjectSpec {
        name: "book",
        shape: B,
        size: [0.16, 0.23, 0.04],
        rooms: &[Living, Office, Bedroom],
    },
    ObjectSpec {
        name: "box",
        shape: B,
        size: [0.25, 0.2, 0.18],
        rooms: &[Office, Hallway],
    },
    ObjectSpec {
        name: "laptop",
        shape: B,
        size: [0.3, 0.22, 0.03],
        rooms: &[Office, Bedroom],
    },
    ObjectSpec {
        name: "cellphone",
        shape: B,
        size: [0.075, 0.15, 0.012],
        rooms: &[Living, Bedroom],
    },
    ObjectSpec {
        name: "folder",
        shape: B,
        size: [0.23, 0.3, 0.02],
        rooms: &[Office],
    },
    ObjectSpec {
        name: "file_sorter",
        shape: B,
        size: [0.25, 0.15, 0.22],
        rooms: &[Office],
    },
    ObjectSpec {
        name: "hard_drive",
        shape: B,
        size: [0.08, 0.12, 0.02],
        rooms: &[Office],
    },
    ObjectSpec {
        name: "board_game",
        shape: B,
        size: [0.28, 0.28, 0.07],
        rooms: &[Living],
    },
    ObjectSpec {
        name: "candle",
        shape: C,
        size: [0.07, 0.07, 0.12],
        rooms: &[Living, Dining, Bathroom],
    },
    ObjectSpec {
        name: "vase",
        shape: C,
        size: [0.12, 0.12, 0.26],
        rooms: &[Living, Dining],
    },
    ObjectSpec {
        name: "clock",
        shape: B,
        size: [0.18, 0.06, 0.18],
        rooms: &[Living, Bedroom],
    },
    ObjectSpec {
        name: "picture_frame",
        shape: B,
        size: [0.2, 0.03, 0.25],
        rooms: &[Living, Bedroom],
    },
    ObjectSpec {
        name: "plant_container",
        shape: C,
        size: [0.2, 0.2, 0.22],
        rooms: &[Living, Office],
    },
    ObjectSpec {
        name: "tissue_box",
        shape: B,
        size: [0.24, 0.12, 0.09],
        rooms: &[Living, Bathroom, Bedroom],
    },
    ObjectSpec {
        name: "stuffed_toy",
        shape: B,
        size: [0.2, 0.15, 0.25],
        rooms: &[Bedroom],
    },
    ObjectSpec {
        name: "toy_vehicle",
        shape: B,
        size: [0.2, 0.1, 0.08],
        rooms: &[Bedroom, Living],
    },
    ObjectSpec {
        name: "action_figure",
        shape: C,
        size: [0.06, 0.06, 0.18],
        rooms: &[Bedroom],
    },
    ObjectSpec {
        name: "shoe",
        shape: B,
        size: [0.28, 0.1, 0.1],
        rooms: &[Hallway, Bedroom],
    },
    ObjectSpec {
        name: "hat",
        shape: C,
        size: [0.28, 0.28, 0.12],
        rooms: &[Hallway, Bedroom],
    },
    ObjectSpec {
        name: "handbag",
        shape: B,
        size: [0.3, 0.14, 0.22],
        rooms: &[Hallway, Bedroom],
    },
    ObjectSpec {
        name: "soap_dispenser",
        shape: C,
        size: [0.07, 0.07, 0.18],
        rooms: &[Bathroom],
    },
    ObjectSpec {
        name: "sponge",
        shape: B,
        size: [0.1, 0.07, 0.04],
        rooms: &[Bathroom, Kitchen],
    },
    ObjectSpec {
        name: "spray_bottle",
        shape: C,
        size: [0.08, 0.08, 0.26],
        rooms: &[Bathroom],
    },
    ObjectSpec {
        name: "hand_towel",
        shape: B,
        size: [0.25, 0.18, 0.05],
        rooms: &[Bathroom],
    },
];

impl ObjectSpec {
    /// The category of this entry.
    pub fn category(&self) -> ObjectCategory {
        // The catalogue only uses names of the OVMM map; a test checks every entry.
        ObjectCategory::from_name(self.name)
            .unwrap_or_else(|| panic!("catalog name {} not in OVMM map", self.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn catalog_uses_ovmm_names_and_small_sizes() {
        assert!(OBJECT_CATALOG.len() >= 30);
        for o in OBJECT_CATALOG {
            assert!(ObjectCategory::from_name(o.name).is_some(), "{}", o.name);
            let largest = o.size.iter().copied().fold(0.0, f32::max);
            // Nominal largest side in 5-30 cm; the generator clamps drawn sizes to the same range.
            assert!((0.05..=0.30).contains(&largest), "{}", o.name);
        }
    }
}

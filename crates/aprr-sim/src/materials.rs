//! Materials: the colour of an instance comes from a material drawn per instance among the
//! plausible materials of its category, and materials are shared between categories (a cup and a
//! glass can both be clear glass or white ceramic; a table and a cabinet both light wood). Colour
//! therefore hints at a category without naming it: an image detector trained on our frames must
//! use shape and context, as on real homes (issue 16; TASK.md section 3).
//!
//! The draw is a hash of the home's seed and the instance id, not a draw from the generator's
//! random stream, so the layout of every home (and every episode) is the same as before materials
//! existed ([`APPEARANCE_VERSION`] 1 had one colour per category).

use crate::scene::{InstanceKind, Scene};
use crate::splitmix64::splitmix64;
use aprr_types::InstanceId;

/// Version of the homes' appearance (colours and textures; layout and episodes are
/// [`crate::GENERATOR_VERSION`]'s). 1: one colour per category; 2: materials per instance.
pub const APPEARANCE_VERSION: u32 = 2;

/// A material: a name and its base colour (sRGB u8) before shading and texture.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Material {
    /// Name, for documentation and tests.
    pub name: &'static str,
    /// Base colour.
    pub color: [u8; 3],
}

const fn m(name: &'static str, color: [u8; 3]) -> Material {
    Material { name, color }
}

const LIGHT_WOOD: Material = m("light_wood", [196, 160, 112]);
const DARK_WOOD: Material = m("dark_wood", [110, 74, 46]);
const WHITE_PAINT: Material = m("white_paint", [222, 219, 210]);
const GREY_PAINT: Material = m("grey_paint", [140, 142, 145]);
const STEEL: Material = m("steel", [168, 170, 172]);
const BRASS: Material = m("brass", [181, 150, 70]);
const CLEAR_GLASS: Material = m("clear_glass", [172, 200, 205]);
const WHITE_CERAMIC: Material = m("white_ceramic", [236, 234, 228]);
const BLUE_CERAMIC: Material = m("blue_ceramic", [70, 110, 160]);
const TERRACOTTA: Material = m("terracotta", [180, 95, 60]);
const BLACK_PLASTIC: Material = m("black_plastic", [42, 42, 45]);
const WHITE_PLASTIC: Material = m("white_plastic", [230, 230, 226]);
const RED_PLASTIC: Material = m("red_plastic", [190, 45, 40]);
const BLUE_PLASTIC: Material = m("blue_plastic", [50, 90, 185]);
const GREEN_PLASTIC: Material = m("green_plastic", [60, 150, 85]);
const YELLOW_PLASTIC: Material = m("yellow_plastic", [222, 190, 55]);
const GREY_FABRIC: Material = m("grey_fabric", [120, 120, 126]);
const BEIGE_FABRIC: Material = m("beige_fabric", [200, 185, 160]);
const BLUE_FABRIC: Material = m("blue_fabric", [72, 86, 122]);
const RED_FABRIC: Material = m("red_fabric", [150, 52, 58]);
const BROWN_LEATHER: Material = m("brown_leather", [120, 72, 42]);
const PAPER: Material = m("paper", [238, 236, 228]);
const CARDBOARD: Material = m("cardboard", [176, 140, 96]);
const MARBLE: Material = m("marble", [214, 212, 206]);
const RED_PRODUCE: Material = m("red_produce", [196, 42, 36]);
const GREEN_PRODUCE: Material = m("green_produce", [112, 160, 60]);
const BROWN_PRODUCE: Material = m("brown_produce", [168, 120, 70]);

/// Materials of objects whose category has no list of its own.
const GENERIC_OBJECT: &[Material] = &[WHITE_PLASTIC, BLACK_PLASTIC, BLUE_PLASTIC, STEEL];
/// Materials of receptacles whose category has no list of its own.
const GENERIC_RECEPTACLE: &[Material] = &[LIGHT_WOOD, DARK_WOOD, WHITE_PAINT, GREY_PAINT];

/// The plausible materials of an object category (by OVMM name).
pub fn object_materials(name: &str) -> &'static [Material] {
    match name {
        "cup" | "glass" => &[CLEAR_GLASS, WHITE_CERAMIC, BLUE_CERAMIC, RED_PLASTIC],
        "bowl" | "plate" => &[WHITE_CERAMIC, BLUE_CERAMIC, CLEAR_GLASS, TERRACOTTA],
        "bottle" | "spray_bottle" => &[CLEAR_GLASS, GREEN_PLASTIC, WHITE_PLASTIC, BLUE_PLASTIC],
        "jug" | "pitcher" => &[CLEAR_GLASS, WHITE_CERAMIC, STEEL, TERRACOTTA],
        "kettle" | "teapot" => &[STEEL, WHITE_CERAMIC, RED_PLASTIC, BLACK_PLASTIC],
        "can" | "canister" => &[STEEL, RED_PLASTIC, WHITE_CERAMIC, GREEN_PLASTIC],
        "apple" | "tomato" => &[RED_PRODUCE, GREEN_PRODUCE, YELLOW_PLASTIC],
        "potato" | "bread" => &[BROWN_PRODUCE, CARDBOARD, BEIGE_FABRIC],
        "casserole" => &[STEEL, RED_PLASTIC, WHITE_CERAMIC, BROWN_PRODUCE],
        "spatula" => &[BLACK_PLASTIC, STEEL, LIGHT_WOOD],
        "lunch_box" | "box" | "tissue_box" => {
            &[CARDBOARD, BLUE_PLASTIC, WHITE_PLASTIC, RED_PLASTIC]
        }
        "book" | "folder" | "file_sorter" | "board_game" => {
            &[PAPER, RED_FABRIC, BLUE_PLASTIC, CARDBOARD, BLACK_PLASTIC]
        }
        "laptop" | "cellphone" | "hard_drive" => &[BLACK_PLASTIC, STEEL, WHITE_PLASTIC],
        "candle" | "soap_dispenser" => &[WHITE_CERAMIC, YELLOW_PLASTIC, CLEAR_GLASS, RED_PLASTIC],
        "vase" | "plant_container" => &[TERRACOTTA, BLUE_CERAMIC, WHITE_CERAMIC, CLEAR_GLASS],
        "clock" | "picture_frame" => &[LIGHT_WOOD, BLACK_PLASTIC, BRASS, WHITE_PLASTIC],
        "stuffed_toy" | "toy_vehicle" | "action_figure" => &[
            RED_PLASTIC,
            BLUE_PLASTIC,
            YELLOW_PLASTIC,
            BEIGE_FABRIC,
            GREEN_PLASTIC,
        ],
        "shoe" | "hat" | "handbag" => &[BROWN_LEATHER, BLACK_PLASTIC, RED_FABRIC, BEIGE_FABRIC],
        "sponge" | "hand_towel" => &[YELLOW_PLASTIC, BLUE_FABRIC, GREEN_PLASTIC, WHITE_PLASTIC],
        _ => GENERIC_OBJECT,
    }
}

/// The plausible materials of a receptacle category (by OVMM name).
pub fn receptacle_materials(name: &str) -> &'static [Material] {
    match name {
        "table" | "counter" | "stand" | "stool" | "bench" | "shelves" | "shoe_rack" => {
            &[LIGHT_WOOD, DARK_WOOD, WHITE_PAINT, MARBLE, GREY_PAINT]
        }
        "cabinet" | "chest_of_drawers" | "wardrobe" | "filing_cabinet" | "trunk" => {
            &[LIGHT_WOOD, DARK_WOOD, WHITE_PAINT, GREY_PAINT]
        }
        "couch" | "chair" | "bed" => &[GREY_FABRIC, BEIGE_FABRIC, BLUE_FABRIC, BROWN_LEATHER],
        "sink" | "toilet" | "bathtub" | "washer_dryer" => &[WHITE_CERAMIC, STEEL, MARBLE],
        "hamper" | "serving_cart" => &[STEEL, LIGHT_WOOD, BEIGE_FABRIC, WHITE_PLASTIC],
        _ => GENERIC_RECEPTACLE,
    }
}

/// The material of instance `id` of kind `kind` in the home of `seed`, and its brightness
/// jitter (0.85-1.15), or `None` for the floor and walls.
pub fn material_of(seed: u64, id: InstanceId, kind: InstanceKind) -> Option<(Material, f32)> {
    let list = match kind {
        InstanceKind::Object(c) => object_materials(c.name()),
        InstanceKind::Receptacle(c) => receptacle_materials(c.name()),
        InstanceKind::Floor | InstanceKind::Wall => return None,
    };
    let h = splitmix64(seed ^ 0x6d61_7465_7269_616c ^ ((id.0 as u64) << 32));
    let material = list[(h % list.len() as u64) as usize];
    let jitter = 0.85 + 0.3 * ((h >> 40) as f32 / (1u64 << 24) as f32);
    Some((material, jitter))
}

/// Paints every object and receptacle of `scene` with its material (see [`material_of`]).
pub fn paint_materials(scene: &mut Scene, seed: u64) {
    for (i, inst) in scene.instances.iter_mut().enumerate() {
        if let Some((material, k)) = material_of(seed, InstanceId(i as u32), inst.kind) {
            inst.color = material
                .color
                .map(|v| (v as f32 * k).clamp(0.0, 255.0) as u8);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_types::ObjectCategory;

    #[test]
    fn look_alikes_share_materials_and_categories_have_several() {
        assert_eq!(object_materials("cup"), object_materials("glass"));
        assert!(object_materials("cup").len() >= 3);
        // A material serves several categories.
        let users = ["cup", "bowl", "jug", "kettle", "can", "candle", "vase"]
            .iter()
            .filter(|n| object_materials(n).contains(&WHITE_CERAMIC))
            .count();
        assert!(users >= 5, "{users}");
    }

    #[test]
    fn one_category_gets_several_materials_across_instances() {
        let cup = InstanceKind::Object(ObjectCategory::from_name("cup").unwrap());
        let seen: std::collections::HashSet<&str> = (0..64)
            .map(|i| material_of(7, InstanceId(i), cup).unwrap().0.name)
            .collect();
        assert_eq!(seen.len(), object_materials("cup").len(), "{seen:?}");
        assert_eq!(
            material_of(7, InstanceId(3), cup),
            material_of(7, InstanceId(3), cup)
        );
        assert_eq!(material_of(7, InstanceId(3), InstanceKind::Wall), None);
    }
}

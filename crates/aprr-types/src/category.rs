//! The OVMM category vocabulary (HomeRobot's example_cat_map.json).
//!
//! Categories are typed indices into these fixed lists, so they are cheap to copy and compare and
//! always have a name.

use std::fmt;

/// The 21 OVMM receptacle categories, in the order of the OVMM category map.
pub const RECEPTACLE_CATEGORIES: [&str; 21] = [
    "bathtub",
    "bed",
    "bench",
    "cabinet",
    "chair",
    "chest_of_drawers",
    "couch",
    "counter",
    "filing_cabinet",
    "hamper",
    "serving_cart",
    "shelves",
    "shoe_rack",
    "sink",
    "stand",
    "stool",
    "table",
    "toilet",
    "trunk",
    "wardrobe",
    "washer_dryer",
];

/// The OVMM object categories, in the order of the OVMM category map. (The map lists both
/// `stuffed toy` and `stuffed_toy`; both are kept so indices match the map.)
pub const OBJECT_CATEGORIES: [&str; 108] = [
    "action_figure",
    "android_figure",
    "apple",
    "backpack",
    "baseballbat",
    "basket",
    "basketball",
    "bath_towel",
    "battery_charger",
    "board_game",
    "book",
    "bottle",
    "bowl",
    "box",
    "bread",
    "bundt_pan",
    "butter_dish",
    "c-clamp",
    "cake_pan",
    "can",
    "can_opener",
    "candle",
    "candle_holder",
    "candy_bar",
    "canister",
    "carrying_case",
    "casserole",
    "cellphone",
    "clock",
    "credit_card",
    "cup",
    "cushion",
    "doll",
    "dumbbell",
    "egg",
    "electric_kettle",
    "electronic_cable",
    "file_sorter",
    "folder",
    "fork",
    "gaming_console",
    "glass",
    "hammer",
    "hand_towel",
    "handbag",
    "hard_drive",
    "hat",
    "helmet",
    "jug",
    "kettle",
    "keychain",
    "knife",
    "ladle",
    "lamp",
    "laptop",
    "laptop_cover",
    "laptop_stand",
    "lunch_box",
    "milk_frother_cup",
    "monitor_stand",
    "mouse_pad",
    "multiport_hub",
    "pan",
    "pen",
    "pencil_case",
    "phone_stand",
    "picture_frame",
    "pitcher",
    "plant_container",
    "plant_saucer",
    "plate",
    "potato",
    "ramekin",
    "scissors",
    "screwdriver",
    "shoe",
    "soap_dish",
    "soap_dispenser",
    "spatula",
    "spectacles",
    "spicemill",
    "sponge",
    "spoon",
    "spray_bottle",
    "squeezer",
    "statue",
    "stuffed toy",
    "stuffed_toy",
    "sushi_mat",
    "tape",
    "teapot",
    "tennis_racquet",
    "tissue_box",
    "tomato",
    "toy_airplane",
    "toy_animal",
    "toy_bee",
    "toy_cactus",
    "toy_construction_set",
    "toy_fire_truck",
    "toy_food",
    "toy_fruits",
    "toy_pineapple",
    "toy_swing",
    "toy_vehicle",
    "tray",
    "vase",
    "watch",
];

macro_rules! category_type {
    ($name:ident, $list:ident, $what:literal) => {
        #[doc = concat!("A typed index into [`", stringify!($list), "`] (an OVMM ", $what, " category).")]
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(u16);

        impl $name {
            /// Number of categories of this kind.
            pub const COUNT: usize = $list.len();

            /// The category with index `i`, or `None` when out of range.
            pub fn new(i: usize) -> Option<Self> {
                (i < Self::COUNT).then_some(Self(i as u16))
            }

            /// The category called `name` (exact OVMM spelling), or `None`.
            pub fn from_name(name: &str) -> Option<Self> {
                $list.iter().position(|n| *n == name).map(|i| Self(i as u16))
            }

            /// Index in the category list.
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// The OVMM name.
            pub fn name(self) -> &'static str {
                $list[self.0 as usize]
            }

            /// All categories of this kind, in index order.
            pub fn all() -> impl Iterator<Item = Self> {
                (0..Self::COUNT).map(|i| Self(i as u16))
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }
    };
}

category_type!(ReceptacleCategory, RECEPTACLE_CATEGORIES, "receptacle");
category_type!(ObjectCategory, OBJECT_CATEGORIES, "object");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        assert_eq!(ReceptacleCategory::COUNT, 21);
        for c in ReceptacleCategory::all() {
            assert_eq!(ReceptacleCategory::from_name(c.name()), Some(c));
        }
        for c in ObjectCategory::all() {
            assert_eq!(ObjectCategory::from_name(c.name()), Some(c));
        }
        assert_eq!(
            ObjectCategory::from_name("cup").map(|c| c.name()),
            Some("cup")
        );
        assert_eq!(ObjectCategory::from_name("unicorn"), None);
        assert_eq!(ReceptacleCategory::new(21), None);
    }
}

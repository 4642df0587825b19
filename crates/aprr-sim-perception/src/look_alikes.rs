//! Look-alike categories the simulated detector confuses (YOLO-World's typical confusions among
//! OVMM categories: similar shape and size).

use aprr_perception::Category;
use aprr_types::{ObjectCategory, ReceptacleCategory};

/// Pairs of look-alike categories by OVMM name; confusion is symmetric.
const OBJECT_PAIRS: &[(&str, &str)] = &[
    ("cup", "glass"),
    ("bottle", "spray_bottle"),
    ("bowl", "plate"),
    ("jug", "pitcher"),
    ("kettle", "teapot"),
    ("can", "canister"),
    ("apple", "tomato"),
    ("book", "folder"),
    ("box", "tissue_box"),
    ("laptop", "hard_drive"),
    ("candle", "soap_dispenser"),
    ("vase", "plant_container"),
    ("stuffed_toy", "toy_vehicle"),
    ("hat", "handbag"),
    ("sponge", "hand_towel"),
    ("casserole", "bread"),
];

const RECEPTACLE_PAIRS: &[(&str, &str)] = &[
    ("table", "counter"),
    ("cabinet", "chest_of_drawers"),
    ("shelves", "shoe_rack"),
    ("couch", "bench"),
    ("stool", "chair"),
    ("stand", "trunk"),
    ("filing_cabinet", "wardrobe"),
    ("sink", "washer_dryer"),
    ("bathtub", "bed"),
    ("hamper", "serving_cart"),
    ("toilet", "sink"),
];

/// The look-alike of `c`, if it has one.
pub fn look_alike(c: Category) -> Option<Category> {
    let other = |pairs: &[(&'static str, &'static str)], name: &str| {
        pairs.iter().find_map(|&(a, b)| {
            if a == name {
                Some(b)
            } else if b == name {
                Some(a)
            } else {
                None
            }
        })
    };
    match c {
        Category::Object(o) => other(OBJECT_PAIRS, o.name())
            .and_then(ObjectCategory::from_name)
            .map(Category::Object),
        Category::Receptacle(r) => other(RECEPTACLE_PAIRS, r.name())
            .and_then(ReceptacleCategory::from_name)
            .map(Category::Receptacle),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_pairs_name_ovmm_categories() {
        for (a, b) in OBJECT_PAIRS {
            assert!(
                ObjectCategory::from_name(a).is_some() && ObjectCategory::from_name(b).is_some(),
                "{a} {b}"
            );
        }
        for (a, b) in RECEPTACLE_PAIRS {
            assert!(
                ReceptacleCategory::from_name(a).is_some()
                    && ReceptacleCategory::from_name(b).is_some(),
                "{a} {b}"
            );
        }
        let cup = Category::Object(ObjectCategory::from_name("cup").unwrap());
        assert_eq!(look_alike(cup).map(|c| c.name()), Some("glass"));
    }
}

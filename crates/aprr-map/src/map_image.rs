//! Pictures of the semantic map: explored floor, obstacles, the visited trail, semantic channels,
//! and overlays (frontier cells, a planned path, a trajectory, viewpoints), cropped to the touched
//! area. Image row 0 is the largest y.

use crate::semantic_map::{Channel, SemanticMap};
use aprr_types::RgbImage;

/// Colours of the semantic channels (object, start receptacle, goal receptacle, other).
const SEMANTIC: [(Channel, [u8; 3]); 4] = [
    (Channel::Other, [150, 190, 150]),
    (Channel::GoalReceptacle, [90, 140, 230]),
    (Channel::StartReceptacle, [240, 170, 40]),
    (Channel::Object, [230, 30, 200]),
];

/// Cells (global indices) drawn in one colour over the map.
#[derive(Clone, Copy, Debug)]
pub struct Overlay<'a> {
    /// Global cell indices.
    pub cells: &'a [usize],
    /// RGB colour.
    pub color: [u8; 3],
}

/// Draws `map` with `overlays` over it (later ones on top), cropped to the touched area plus a
/// margin, `scale` pixels per cell.
pub fn map_image(map: &SemanticMap, overlays: &[Overlay<'_>], scale: usize) -> RgbImage {
    let g = map.geometry();
    let [r0, c0, r1, c1] = map.bbox();
    let (r0, c0) = (r0.saturating_sub(10), c0.saturating_sub(10));
    let (r1, c1) = ((r1 + 10).min(g.rows - 1), (c1 + 10).min(g.cols - 1));
    let (rows, cols) = (r1 - r0 + 1, c1 - c0 + 1);
    let mut img = RgbImage::new(rows * scale, cols * scale);
    let mut paint = |k: usize, color: [u8; 3]| {
        let (r, c) = (k / g.cols, k % g.cols);
        if r < r0 || r > r1 || c < c0 || c > c1 {
            return;
        }
        let (y, x) = ((r1 - r) * scale, (c - c0) * scale);
        for dy in 0..scale {
            for dx in 0..scale {
                let i = 3 * ((y + dy) * img.width + x + dx);
                img.data[i..i + 3].copy_from_slice(&color);
            }
        }
    };
    for r in r0..=r1 {
        for c in c0..=c1 {
            let k = g.index(r, c);
            let mut color = if map.layer(Channel::Explored)[k] == 1 {
                [235, 235, 235]
            } else {
                [70, 70, 70]
            };
            if map.layer(Channel::BeenClose)[k] == 1 {
                color = [215, 225, 240];
            }
            if map.layer(Channel::Obstacle)[k] == 1 {
                color = [30, 30, 30];
            }
            if map.collisions()[k] == 1 {
                color = [150, 0, 0];
            }
            for (ch, c) in SEMANTIC {
                if map.layer(ch)[k] == 1 {
                    color = c;
                }
            }
            if map.layer(Channel::Visited)[k] == 1 {
                color = [40, 90, 220];
            }
            paint(k, color);
        }
    }
    for o in overlays {
        for &k in o.cells {
            paint(k, o.color);
        }
    }
    paint(map.agent_cell(), [0, 180, 0]);
    img
}

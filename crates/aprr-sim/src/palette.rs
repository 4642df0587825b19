//! Category colours of appearance version 1. Generated homes still draw their brightness jitter
//! from the layout's stream (so the stream, and every layout, is unchanged) and are then painted
//! with per-instance materials (`materials.rs`); only the walls keep [`WALL_COLOR`].

use aprr_types::{ObjectCategory, ReceptacleCategory};

/// A stable pseudo-random hue from a name (FNV-1a hash), as an RGB colour with the given
/// saturation and value.
fn color_of(name: &str, saturation: f32, value: f32) -> [u8; 3] {
    let mut h: u32 = 0x811c_9dc5;
    for b in name.bytes() {
        h ^= b as u32;
        h = h.wrapping_mul(0x0100_0193);
    }
    let hue = (h % 360) as f32 / 60.0;
    let c = value * saturation;
    let x = c * (1.0 - (hue % 2.0 - 1.0).abs());
    let (r, g, b) = match hue as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = value - c;
    [r, g, b].map(|v| ((v + m) * 255.0) as u8)
}

/// Base colour of a receptacle category (muted, furniture-like).
pub fn receptacle_color(c: ReceptacleCategory) -> [u8; 3] {
    color_of(c.name(), 0.45, 0.7)
}

/// Base colour of an object category (saturated: small objects stand out as they do in OVMM).
pub fn object_color(c: ObjectCategory) -> [u8; 3] {
    color_of(c.name(), 0.8, 0.95)
}

/// Wall colour.
pub const WALL_COLOR: [u8; 3] = [205, 200, 190];

/// Scales a colour by `k` (brightness jitter per instance).
pub fn scaled(c: [u8; 3], k: f32) -> [u8; 3] {
    c.map(|v| (v as f32 * k).clamp(0.0, 255.0) as u8)
}

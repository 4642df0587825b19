//! Fast-marching geodesic distances: within 2% of Euclidean in free space, and within 3% of the
//! exact shortest path around a wall.

use aprr_sim::{GeodesicField, NavGrid, SimConfig, home_from_ascii};
use glam::Vec2;

fn open_room() -> NavGrid {
    let plan = format!(
        "{}\n{}{}",
        "#".repeat(24),
        format!("#{}#\n", ".".repeat(22)).repeat(22),
        "#".repeat(24)
    );
    home_from_ascii(&plan, 0.5, &SimConfig::default())
        .unwrap()
        .nav
}

#[test]
fn free_space_distances_are_within_two_percent_of_euclidean() {
    let nav = open_room();
    let source = Vec2::new(6.02, 5.97);
    let field = GeodesicField::compute(&nav, &[source]);
    let g = nav.geometry;
    let mut checked = 0;
    for i in 0..g.len() {
        let p = g.center(i / g.cols, i % g.cols);
        if !nav.navigable[i] {
            assert!(field.distance[i].is_infinite());
            continue;
        }
        let e = (p - source).length();
        if e < 0.25 {
            continue;
        }
        let d = field.distance[i];
        assert!(
            (d - e).abs() <= 0.02 * e,
            "cell at {p}: fmm {d} vs euclid {e}"
        );
        checked += 1;
    }
    assert!(checked > 10_000, "{checked}");
    // Interpolated queries between cell centres agree too.
    let q = Vec2::new(9.013, 2.531);
    let e = (q - source).length();
    assert!((field.distance_at(q) - e).abs() <= 0.02 * e);
}

#[test]
fn around_a_wall_the_distance_matches_the_exact_shortest_path() {
    // A 12 m x 12 m room with a wall at x = 6.5..7.0 m from the bottom up to y = 7.5 m.
    let mut rows = Vec::new();
    for r in 0..26 {
        let y_from_top = r;
        let row: String = (0..26)
            .map(|c| {
                let border = r == 0 || r == 25 || c == 0 || c == 25;
                let wall = c == 13 && y_from_top >= 25 - 14;
                if border || wall { '#' } else { '.' }
            })
            .collect();
        rows.push(row);
    }
    let nav = home_from_ascii(&rows.join("\n"), 0.5, &SimConfig::default())
        .unwrap()
        .nav;
    let (s, t) = (Vec2::new(4.0, 3.0), Vec2::new(9.5, 3.0));
    let field = GeodesicField::compute(&nav, &[s]);
    // The obstacle as the navigable set sees it: the free corners just around the wall's top.
    let free = |p: Vec2| nav.is_navigable(p);
    let x_left = (0..200)
        .map(|k| 6.5 - 0.01 * k as f32)
        .find(|&x| free(Vec2::new(x, 3.0)))
        .unwrap();
    let x_right = (0..200)
        .map(|k| 7.0 + 0.01 * k as f32)
        .find(|&x| free(Vec2::new(x, 3.0)))
        .unwrap();
    let y_top = (0..300)
        .map(|k| 7.0 + 0.01 * k as f32)
        .find(|&y| free(Vec2::new(6.75, y)))
        .unwrap();
    let (a, b) = (Vec2::new(x_left, y_top), Vec2::new(x_right, y_top));
    let exact = (a - s).length() + (b - a).length() + (t - b).length();
    let d = field.distance_at(t);
    assert!(
        (d - exact).abs() <= 0.03 * exact,
        "fmm {d} vs exact {exact}"
    );
    assert!(d > (t - s).length() + 3.0, "the wall forces a detour");
}

//! The semantic map on synthetic depth: a wall at 2.00 m lands at 2.00 m +- 1 cell, the floor
//! never becomes obstacle, points above the band are ignored, a sweep explores all around;
//! F and D on a known trajectory; frontiers on a hand-drawn map.

use aprr_map::{Channel, MapConfig, SemanticMap};
use aprr_perception::{Detections, Vocabulary};
use aprr_types::{DepthImage, Goal, ObjectCategory, Observation, ReceptacleCategory, RgbImage};
use glam::Vec3;

const H: usize = 160;
const W: usize = 120;

fn goal() -> Goal {
    Goal {
        object: ObjectCategory::from_name("cup").unwrap(),
        start_receptacle: ReceptacleCategory::from_name("table").unwrap(),
        goal_receptacle: ReceptacleCategory::from_name("sink").unwrap(),
    }
}

/// Depth of a scene made of the floor and, optionally, a wall plane x = `wall_x` (agent frame)
/// spanning heights `wall_z`, seen by a camera at 1.31 m with pitch `tilt_deg`, agent at the origin facing +x.
fn synthetic_depth(tilt_deg: f32, wall: Option<(f32, (f32, f32))>) -> DepthImage {
    let f = (W as f32 / 2.0) / (21.0f32.to_radians()).tan();
    let (st, ct) = tilt_deg.to_radians().sin_cos();
    let mut d = DepthImage::new(H, W);
    for r in 0..H {
        for c in 0..W {
            let x = (c as f32 + 0.5 - W as f32 / 2.0) / f;
            let y = -(r as f32 + 0.5 - H as f32 / 2.0) / f;
            // Agent frame: forward (ct, 0, st), up (-st, 0, ct), right (0, -1, 0).
            let a = Vec3::new(ct, 0.0, st)
                + Vec3::new(-st, 0.0, ct) * y
                + Vec3::new(0.0, -1.0, 0.0) * x;
            let mut t = if a.z < 0.0 {
                1.31 / -a.z
            } else {
                f32::INFINITY
            };
            if let Some((wx, (z0, z1))) = wall {
                let tw = wx / a.x;
                let z = 1.31 + tw * a.z;
                if a.x > 0.0 && tw < t && z >= z0 && z <= z1 {
                    t = tw;
                }
            }
            d.data[r * W + c] = if t.is_finite() { t.min(10.0) } else { 0.0 };
        }
    }
    d
}

fn obs(depth: DepthImage, gps: [f32; 2], compass: f32) -> Observation {
    Observation {
        rgb: RgbImage::new(H, W),
        depth,
        gps,
        compass,
        goal: goal(),
        step: 0,
    }
}

/// Updates `map` with one frame of `depth` at pose (`gps`, `compass`), without detections.
fn see(map: &mut SemanticMap, depth: DepthImage, gps: [f32; 2], compass: f32) {
    map.update(
        &obs(depth, gps, compass),
        &Detections::default(),
        &Vocabulary::for_goal(goal()),
        None,
    )
    .unwrap();
}

fn map_with(tilt_deg: f32) -> SemanticMap {
    let mut c = MapConfig::default();
    c.camera.tilt_deg = tilt_deg;
    SemanticMap::new(c).unwrap()
}

fn cell_x(map: &SemanticMap, k: usize) -> (f32, f32) {
    let g = map.geometry();
    let p = g.center(k / g.cols, k % g.cols);
    (p.x, p.y)
}

#[test]
fn a_wall_at_two_metres_lands_at_two_metres() {
    let mut map = map_with(-30.0);
    let depth = synthetic_depth(-30.0, Some((2.0, (0.0, 2.5))));
    see(&mut map, depth, [0.0, 0.0], 0.0);
    let cells: Vec<usize> = (0..map.layer(Channel::Obstacle).len())
        .filter(|&k| map.layer(Channel::Obstacle)[k] == 1)
        .collect();
    assert!(cells.len() > 20, "{} obstacle cells", cells.len());
    for &k in &cells {
        let (x, _) = cell_x(&map, k);
        assert!(
            (x - 2.0).abs() <= 0.05 + 0.025,
            "obstacle cell centre at x = {x}"
        );
    }
}

#[test]
fn the_floor_is_never_obstacle_and_points_above_the_band_are_ignored() {
    let mut map = map_with(-30.0);
    see(&mut map, synthetic_depth(-30.0, None), [0.0, 0.0], 0.0);
    assert_eq!(
        map.layer(Channel::Obstacle)
            .iter()
            .filter(|&&v| v == 1)
            .count(),
        0
    );
    assert!(
        map.layer(Channel::Explored)
            .iter()
            .filter(|&&v| v == 1)
            .count()
            > 1000
    );

    // Level camera, a wall only between 1.5 m and 2.5 m (above camera height + 1 cm).
    let mut map = map_with(0.0);
    see(
        &mut map,
        synthetic_depth(0.0, Some((2.0, (1.5, 2.5)))),
        [0.0, 0.0],
        0.0,
    );
    assert_eq!(
        map.layer(Channel::Obstacle)
            .iter()
            .filter(|&&v| v == 1)
            .count(),
        0
    );
    // The same wall reaching down into the band is seen.
    let mut map = map_with(0.0);
    see(
        &mut map,
        synthetic_depth(0.0, Some((2.0, (0.0, 2.5)))),
        [0.0, 0.0],
        0.0,
    );
    assert!(
        map.layer(Channel::Obstacle)
            .iter()
            .filter(|&&v| v == 1)
            .count()
            > 20
    );
}

#[test]
fn a_full_turn_explores_all_around() {
    let mut map = map_with(-30.0);
    let depth = synthetic_depth(-30.0, None);
    let mut last = 0;
    for k in 0..12 {
        let yaw = k as f32 * 30f32.to_radians();
        see(&mut map, depth.clone(), [0.0, 0.0], yaw);
        let n = map
            .layer(Channel::Explored)
            .iter()
            .filter(|&&v| v == 1)
            .count();
        assert!(n > last, "turn {k}: explored did not grow ({n} <= {last})");
        last = n;
    }
    for k in 0..36 {
        let a = k as f32 * 10f32.to_radians();
        for r in [0.3, 1.5, 2.5] {
            let cell = map.cell_index(glam::Vec2::from_angle(a) * r).unwrap();
            assert_eq!(
                map.layer(Channel::Explored)[cell],
                1,
                "direction {k}, {r} m"
            );
        }
    }
}

#[test]
fn visit_frequency_and_path_density_on_a_known_trajectory() {
    let mut map = SemanticMap::new(MapConfig {
        density_tau: 1,
        ..Default::default()
    })
    .unwrap();
    let empty = DepthImage::new(H, W);
    // Cell centres along +x: cells 0, 1, 2, 3, then back to 0 (one cell is 5 cm).
    let xs = [0.025, 0.075, 0.125, 0.175, 0.025];
    for &x in &xs {
        see(&mut map, empty.clone(), [x, 0.025], 0.0);
    }
    let g = *map.geometry();
    let at = |dc: usize| g.index(480, 480 + dc);
    assert_eq!(
        [0, 1, 2, 3, 4].map(|dc| map.visits()[at(dc)]),
        [2, 1, 1, 1, 0]
    );
    // D = visited cells (F > 0) in the 3x3 window: at cell 1 the row holds cells 0, 1, 2.
    assert_eq!(
        [0, 1, 2, 3, 4, 5].map(|dc| map.density()[at(dc)]),
        [2, 3, 3, 2, 1, 0]
    );
    assert_eq!(
        map.density()[g.index(481, 481)],
        3,
        "the row above sees the same three cells"
    );
    assert_eq!(map.density()[g.index(482, 481)], 0);
}

#[test]
fn frontier_cells_of_a_hand_drawn_map() {
    let mut map = SemanticMap::new(MapConfig::default()).unwrap();
    let g = *map.geometry();
    // Explored: a 5 x 5 square at rows/cols 100..105; an obstacle at its left edge's middle.
    for r in 100..105 {
        for c in 100..105 {
            map.layer_mut(Channel::Explored)[g.index(r, c)] = 1;
            map.touch_cell(g.index(r, c));
        }
    }
    map.layer_mut(Channel::Obstacle)[g.index(102, 100)] = 1;
    let mut f = Vec::new();
    map.frontier(&mut f);
    let mut expected: Vec<usize> = Vec::new();
    for r in 100..105 {
        for c in 100..105 {
            let edge = r == 100 || r == 104 || c == 100 || c == 104;
            if edge && (r, c) != (102, 100) {
                expected.push(g.index(r, c));
            }
        }
    }
    assert_eq!(f, expected);
}

#[test]
fn frontier_cells_of_a_wide_map_with_holes_match_their_definition() {
    // 150 columns of explored cells (three 64-cell chunks per row) with scattered unexplored
    // holes and obstacles: every cell is checked against the definition.
    let mut map = SemanticMap::new(MapConfig::default()).unwrap();
    let g = *map.geometry();
    for r in 200..230 {
        for c in 300..450 {
            let hole = (r * 7 + c * 13) % 29 == 0;
            map.layer_mut(Channel::Explored)[g.index(r, c)] = u8::from(!hole);
            map.layer_mut(Channel::Obstacle)[g.index(r, c)] = u8::from((r + c * 3) % 17 == 0);
            map.touch_cell(g.index(r, c));
        }
    }
    let mut f = Vec::new();
    map.frontier(&mut f);
    let (e, o) = (map.layer(Channel::Explored), map.layer(Channel::Obstacle));
    let expected: Vec<usize> = (0..g.len())
        .filter(|&k| {
            let (r, c) = (k / g.cols, k % g.cols);
            (199..=230).contains(&r)
                && (299..=450).contains(&c)
                && e[k] == 1
                && o[k] == 0
                && [k - 1, k + 1, k - g.cols, k + g.cols]
                    .iter()
                    .any(|&n| e[n] == 0)
        })
        .collect();
    assert!(expected.len() > 300, "{}", expected.len());
    assert_eq!(f, expected);
}

#[test]
fn wrong_shape_observations_are_errors() {
    let mut map = SemanticMap::new(MapConfig::default()).unwrap();
    let mut o = obs(DepthImage::new(H, W), [0.0, 0.0], 0.0);
    o.depth.data.truncate(10);
    let e = map
        .update(
            &o,
            &Detections::default(),
            &Vocabulary::for_goal(goal()),
            None,
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("160x120"), "{e}");
}

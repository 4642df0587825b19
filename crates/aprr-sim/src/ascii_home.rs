//! Hand-built homes from ASCII floor plans, for tests and examples.
//!
//! Each character is a square of `cell` metres; row 0 of the text is the *top* (largest y).
//! `#` is a full-height wall block, `.` free floor, `T` a table cell (4-connected `T`/`o` cells
//! form one 0.75 m table), `o` a table cell with a cup in its centre, `S` a shelf block
//! (0.9 m, no objects). Everything else is an error.

use crate::config::SimConfig;
use crate::error::{SimError, SimResult};
use crate::floor_plan::{FloorPlan, WALL_HEIGHT};
use crate::furniture::Surface;
use crate::home::{Home, PlacedObject, Receptacle};
use crate::nav_grid::NavGrid;
use crate::palette::{WALL_COLOR, object_color, receptacle_color};
use crate::room::{Room, RoomKind};
use crate::scene::{Instance, InstanceKind, Scene};
use crate::shape::{Cuboid, Cylinder, Rect, Shape};
use crate::viewpoints::compute_viewpoints;
use aprr_types::{HomeIndex, ObjectCategory, ReceptacleCategory, Split};
use glam::Vec2;

/// Table height of ASCII homes (m).
const TABLE_Z: f32 = 0.75;

/// Builds a home from an ASCII plan with `cell`-metre characters (see the module docs).
pub fn home_from_ascii(plan: &str, cell: f32, config: &SimConfig) -> SimResult<Home> {
    let rows: Vec<&str> = plan
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let bad = |m: String| SimError::Config {
        field: "ascii plan".into(),
        message: m,
    };
    let h = rows.len();
    let w = rows.first().map_or(0, |r| r.chars().count());
    if h == 0 || w == 0 || rows.iter().any(|r| r.chars().count() != w) {
        return Err(bad("rows must be non-empty and of equal length".into()));
    }
    let grid: Vec<Vec<char>> = rows.iter().map(|r| r.chars().collect()).collect();
    let at = |r: usize, c: usize| grid[r][c];
    let cell_rect = |r: usize, c: usize| {
        let min = Vec2::new(c as f32 * cell, (h - 1 - r) as f32 * cell);
        Rect::new(min, min + Vec2::splat(cell))
    };
    let mut scene = Scene::new();
    let wall = scene.add_instance(Instance {
        kind: InstanceKind::Wall,
        color: WALL_COLOR,
        texture_freq: 1.0,
    });
    let mut receptacles = Vec::new();
    let mut objects = Vec::new();
    let mut seen = vec![vec![false; w]; h];
    for r in 0..h {
        for c in 0..w {
            match at(r, c) {
                '.' | 'T' | 'o' => {}
                '#' => scene.add_solid(
                    wall,
                    Shape::Cuboid(Cuboid::on_rect(cell_rect(r, c), 0.0, WALL_HEIGHT)),
                ),
                'S' => {
                    let cat = ReceptacleCategory::from_name("shelves").expect("OVMM name");
                    let id = scene.add_instance(Instance {
                        kind: InstanceKind::Receptacle(cat),
                        color: receptacle_color(cat),
                        texture_freq: 4.0,
                    });
                    scene.add_solid(
                        id,
                        Shape::Cuboid(Cuboid::on_rect(cell_rect(r, c), 0.0, 0.9)),
                    );
                    receptacles.push(Receptacle {
                        id,
                        category: cat,
                        room: 0,
                        footprint: cell_rect(r, c),
                        surfaces: vec![],
                    });
                }
                ch => {
                    return Err(bad(format!(
                        "unknown character `{ch}` at row {r}, column {c}"
                    )));
                }
            }
        }
    }
    // Tables: 4-connected regions of T/o, one instance each with one solid per cell.
    let table = ReceptacleCategory::from_name("table").expect("OVMM name");
    let cup = ObjectCategory::from_name("cup").expect("OVMM name");
    for r in 0..h {
        for c in 0..w {
            if seen[r][c] || !matches!(at(r, c), 'T' | 'o') {
                continue;
            }
            let id = scene.add_instance(Instance {
                kind: InstanceKind::Receptacle(table),
                color: receptacle_color(table),
                texture_freq: 4.0,
            });
            let ri = receptacles.len();
            let mut stack = vec![(r, c)];
            seen[r][c] = true;
            let mut cells = Vec::new();
            while let Some((rr, cc)) = stack.pop() {
                cells.push((rr, cc));
                let nbrs = [
                    (rr.wrapping_sub(1), cc),
                    (rr + 1, cc),
                    (rr, cc.wrapping_sub(1)),
                    (rr, cc + 1),
                ];
                for (nr, nc) in nbrs {
                    if nr < h && nc < w && !seen[nr][nc] && matches!(at(nr, nc), 'T' | 'o') {
                        seen[nr][nc] = true;
                        stack.push((nr, nc));
                    }
                }
            }
            cells.sort();
            let mut footprint: Option<Rect> = None;
            let mut surfaces = Vec::new();
            for &(rr, cc) in &cells {
                let cr = cell_rect(rr, cc);
                scene.add_solid(id, Shape::Cuboid(Cuboid::on_rect(cr, 0.0, TABLE_Z)));
                footprint =
                    Some(footprint.map_or(cr, |f| Rect::new(f.min.min(cr.min), f.max.max(cr.max))));
                surfaces.push(Surface {
                    rect: cr,
                    z: TABLE_Z,
                    clearance: 1.0,
                });
                if at(rr, cc) == 'o' {
                    let oid = scene.add_instance(Instance {
                        kind: InstanceKind::Object(cup),
                        color: object_color(cup),
                        texture_freq: 20.0,
                    });
                    let center = cr.center();
                    scene.add_solid(
                        oid,
                        Shape::Cylinder(Cylinder {
                            center,
                            radius: 0.04,
                            z0: TABLE_Z,
                            z1: TABLE_Z + 0.1,
                        }),
                    );
                    objects.push(PlacedObject {
                        id: oid,
                        category: cup,
                        receptacle: ri,
                        surface: surfaces.len() - 1,
                        center: center.extend(TABLE_Z + 0.05),
                        footprint: Rect::from_center(center, Vec2::splat(0.08)),
                        height: 0.1,
                    });
                }
            }
            let footprint = footprint.expect("a region has a cell");
            receptacles.push(Receptacle {
                id,
                category: table,
                room: 0,
                footprint,
                surfaces,
            });
        }
    }
    let footprint = Rect::new(Vec2::ZERO, Vec2::new(w as f32 * cell, h as f32 * cell));
    let nav = NavGrid::build(
        &scene,
        &[footprint],
        config.nav.cell_m,
        config.nav.agent_radius_m,
        config.nav.agent_height_m,
    );
    let main_component = nav.largest_component().unwrap_or(u32::MAX);
    let plan = FloorPlan {
        footprint,
        rooms: vec![Room {
            kind: RoomKind::Living,
            rect: footprint,
        }],
        doors: vec![],
        walls: vec![],
    };
    let mut home = Home {
        split: Split::Train,
        index: HomeIndex(0),
        seed: 0,
        plan,
        scene,
        receptacles,
        objects,
        viewpoints: vec![],
        nav,
        main_component,
    };
    home.viewpoints = compute_viewpoints(&home, &config.episode);
    Ok(home)
}

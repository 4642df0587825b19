//! Floor plans: a rectangular footprint of 100-300 m^2 split into 4-10 rooms by recursive
//! partition, rooms typed by size, doors on a random spanning tree of the room adjacency plus
//! a few extra ones, and walls with gaps for the doors (TASK.md section 3).

use crate::room::{Door, Room, RoomKind};
use crate::shape::{Cuboid, Rect};
use glam::{Vec2, Vec3};
use rand::Rng;
use rand::seq::SliceRandom;

/// Wall thickness (m).
pub const WALL_THICKNESS: f32 = 0.1;
/// Wall height (m).
pub const WALL_HEIGHT: f32 = 2.5;
/// Shortest room side the partition makes (m).
const MIN_ROOM_SIDE: f32 = 2.4;
/// Shared wall length needed for a door: the widest door plus 0.2 m on each side (m).
const MIN_SHARED_WALL: f32 = 1.6;

/// Rooms, doors and walls of a home.
#[derive(Clone, Debug)]
pub struct FloorPlan {
    /// The outer rectangle between outer wall centre lines (m).
    pub footprint: Rect,
    /// Rooms, a partition of the footprint.
    pub rooms: Vec<Room>,
    /// Doors between rooms.
    pub doors: Vec<Door>,
    /// Wall boxes (m).
    pub walls: Vec<Cuboid>,
}

fn snap(v: f32) -> f32 {
    (v / 0.05).round() * 0.05
}

/// Generates a floor plan, or `None` when this draw left some room without a door (the caller
/// draws again).
pub fn generate_floor_plan(rng: &mut impl Rng) -> Option<FloorPlan> {
    // Drawn 2 m^2 inside 100-300 m^2 so that snapping the sides to 5 cm keeps it in range.
    let area: f32 = rng.random_range(102.0..298.0);
    let aspect: f32 = rng.random_range(1.0..1.7);
    let w = snap((area * aspect).sqrt());
    let h = snap(area / w);
    let footprint = Rect::new(Vec2::ZERO, Vec2::new(w, h));
    let wanted = ((area / 30.0 + rng.random_range(-1.0..1.0)).round() as usize).clamp(4, 10);
    let rects = partition(footprint, wanted, rng);
    if rects.len() < 4 {
        return None;
    }
    let rooms = assign_kinds(&rects);
    let doors = place_doors(&rooms, rng)?;
    let walls = build_walls(footprint, &rooms, &doors);
    Some(FloorPlan {
        footprint,
        rooms,
        doors,
        walls,
    })
}

/// Splits the largest splittable rectangle along its longer side until `wanted` rectangles exist.
fn partition(footprint: Rect, wanted: usize, rng: &mut impl Rng) -> Vec<Rect> {
    let mut rects = vec![footprint];
    while rects.len() < wanted {
        let splittable = |r: &Rect| r.size().max_element() >= 2.0 * MIN_ROOM_SIDE;
        let Some((i, _)) = rects
            .iter()
            .enumerate()
            .filter(|(_, r)| splittable(r))
            .max_by(|a, b| a.1.area().total_cmp(&b.1.area()))
        else {
            break;
        };
        let r = rects.swap_remove(i);
        let along_x = r.size().x >= r.size().y;
        let len = if along_x { r.size().x } else { r.size().y };
        let lo = MIN_ROOM_SIDE.max(0.35 * len);
        let hi = (len - MIN_ROOM_SIDE).min(0.65 * len);
        let cut = snap(rng.random_range(lo..=hi.max(lo)));
        let (a, b) = if along_x {
            let x = r.min.x + cut;
            (
                Rect::new(r.min, Vec2::new(x, r.max.y)),
                Rect::new(Vec2::new(x, r.min.y), r.max),
            )
        } else {
            let y = r.min.y + cut;
            (
                Rect::new(r.min, Vec2::new(r.max.x, y)),
                Rect::new(Vec2::new(r.min.x, y), r.max),
            )
        };
        rects.push(a);
        rects.push(b);
    }
    // Canonical order (by position) so the result does not depend on the split order.
    rects.sort_by(|a, b| {
        (a.min.y, a.min.x)
            .partial_cmp(&(b.min.y, b.min.x))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rects
}

/// Largest room: living; next: kitchen; smallest: bathroom; long narrow rooms: hallways; the rest
/// bedrooms, dining, office, a second bathroom, in order of size.
fn assign_kinds(rects: &[Rect]) -> Vec<Room> {
    let mut order: Vec<usize> = (0..rects.len()).collect();
    order.sort_by(|&a, &b| rects[b].area().total_cmp(&rects[a].area()).then(a.cmp(&b)));
    let mut kinds = vec![RoomKind::Bedroom; rects.len()];
    let extras = [
        RoomKind::Bedroom,
        RoomKind::Dining,
        RoomKind::Bedroom,
        RoomKind::Office,
        RoomKind::Bathroom,
        RoomKind::Bedroom,
        RoomKind::Office,
    ];
    let mut next_extra = 0;
    for (rank, &i) in order.iter().enumerate() {
        let s = rects[i].size();
        let narrow = s.max_element() / s.min_element() > 2.3 && s.min_element() < 3.0;
        kinds[i] = match rank {
            0 => RoomKind::Living,
            1 => RoomKind::Kitchen,
            r if r == order.len() - 1 => RoomKind::Bathroom,
            _ if narrow => RoomKind::Hallway,
            _ => {
                next_extra += 1;
                extras[(next_extra - 1) % extras.len()]
            }
        };
    }
    rects
        .iter()
        .zip(kinds)
        .map(|(&rect, kind)| Room { kind, rect })
        .collect()
}

/// A wall segment two rooms share: `(along_y, line, start, end)`.
fn shared_wall(a: &Rect, b: &Rect) -> Option<(bool, f32, f32, f32)> {
    let eps = 1e-3;
    let vertical = if (a.max.x - b.min.x).abs() < eps {
        Some(a.max.x)
    } else if (b.max.x - a.min.x).abs() < eps {
        Some(a.min.x)
    } else {
        None
    };
    if let Some(x) = vertical {
        let (s, e) = (a.min.y.max(b.min.y), a.max.y.min(b.max.y));
        return (e - s >= MIN_SHARED_WALL).then_some((true, x, s, e));
    }
    let horizontal = if (a.max.y - b.min.y).abs() < eps {
        Some(a.max.y)
    } else if (b.max.y - a.min.y).abs() < eps {
        Some(a.min.y)
    } else {
        None
    };
    let y = horizontal?;
    let (s, e) = (a.min.x.max(b.min.x), a.max.x.min(b.max.x));
    (e - s >= MIN_SHARED_WALL).then_some((false, y, s, e))
}

/// Doors on a random spanning tree of the adjacency graph, plus extra doors with probability 0.25.
fn place_doors(rooms: &[Room], rng: &mut impl Rng) -> Option<Vec<Door>> {
    let mut edges = Vec::new();
    for i in 0..rooms.len() {
        for j in i + 1..rooms.len() {
            if let Some(w) = shared_wall(&rooms[i].rect, &rooms[j].rect) {
                edges.push((i, j, w));
            }
        }
    }
    edges.shuffle(rng);
    let mut parent: Vec<usize> = (0..rooms.len()).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        if p[i] != i {
            let r = find(p, p[i]);
            p[i] = r;
        }
        p[i]
    }
    let mut doors = Vec::new();
    for (i, j, (along_y, line, s, e)) in edges {
        let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
        let joins = ri != rj;
        if joins || rng.random_bool(0.25) {
            parent[ri] = rj;
            let width = rng.random_range(0.9..=1.2);
            let start = snap(rng.random_range(s + 0.2..=(e - 0.2 - width).max(s + 0.2)));
            doors.push(Door {
                rooms: (i, j),
                along_y,
                line,
                span: (start, start + width),
            });
        }
    }
    let root = find(&mut parent, 0);
    (0..rooms.len())
        .all(|i| find(&mut parent, i) == root)
        .then_some(doors)
}

/// Every room draws its low-x and low-y walls, plus its high sides on the outer boundary, so each
/// wall line is drawn once; door openings are cut out.
fn build_walls(footprint: Rect, rooms: &[Room], doors: &[Door]) -> Vec<Cuboid> {
    let eps = 1e-3;
    let mut walls = Vec::new();
    for r in rooms.iter().map(|r| r.rect) {
        let mut sides = vec![
            (true, r.min.x, r.min.y, r.max.y),
            (false, r.min.y, r.min.x, r.max.x),
        ];
        if (r.max.x - footprint.max.x).abs() < eps {
            sides.push((true, r.max.x, r.min.y, r.max.y));
        }
        if (r.max.y - footprint.max.y).abs() < eps {
            sides.push((false, r.max.y, r.min.x, r.max.x));
        }
        for (along_y, line, s, e) in sides {
            let mut cuts: Vec<(f32, f32)> = doors
                .iter()
                .filter(|d| {
                    d.along_y == along_y
                        && (d.line - line).abs() < eps
                        && d.span.1 > s
                        && d.span.0 < e
                })
                .map(|d| d.span)
                .collect();
            cuts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut from = s - 0.5 * WALL_THICKNESS;
            for (a, b) in cuts
                .into_iter()
                .chain([(e + 0.5 * WALL_THICKNESS, f32::INFINITY)])
            {
                if a > from + 1e-4 {
                    walls.push(wall_box(along_y, line, from, a));
                }
                from = b;
            }
        }
    }
    walls
}

fn wall_box(along_y: bool, line: f32, a: f32, b: f32) -> Cuboid {
    let t = 0.5 * WALL_THICKNESS;
    if along_y {
        Cuboid::new(
            Vec3::new(line - t, a, 0.0),
            Vec3::new(line + t, b, WALL_HEIGHT),
        )
    } else {
        Cuboid::new(
            Vec3::new(a, line - t, 0.0),
            Vec3::new(b, line + t, WALL_HEIGHT),
        )
    }
}

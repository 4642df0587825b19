//! The procedural home generator (TASK.md section 3): floor plan, furniture by room type, small
//! objects on receptacle surfaces, the navigable grid, validation, and viewpoints.
//!
//! Home k of a split is a pure function of (split, k, [`GENERATOR_VERSION`]): every random draw
//! comes from a ChaCha8 stream seeded from those three numbers (and the attempt number when a
//! draw is rejected).

use crate::config::SimConfig;
use crate::error::{SimError, SimResult};
use crate::floor_plan::{FloorPlan, generate_floor_plan};
use crate::furniture::{Facing, Placement, ReceptacleModel, build_receptacle, sample_dims};
use crate::home::{GENERATOR_VERSION, Home, PlacedObject, Receptacle};
use crate::materials::paint_materials;
use crate::nav_grid::NavGrid;
use crate::object_catalog::{OBJECT_CATALOG, ObjectShape, ObjectSpec};
use crate::palette::{WALL_COLOR, object_color, receptacle_color, scaled};
use crate::room::{Room, RoomKind};
use crate::scene::{Instance, InstanceKind, Scene};
use crate::shape::{Cuboid, Cylinder, Rect, Shape};
use crate::splitmix64::splitmix64;
use crate::viewpoints::compute_viewpoints;
use aprr_types::{HomeIndex, ObjectCategory, ReceptacleCategory, Split};
use glam::{Vec2, Vec3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Free gap kept between furniture groups so the 0.6 m wide agent can pass (m).
const FURNITURE_GAP: f32 = 0.75;
/// Depth of the furniture-free zone on both sides of a door (m).
const DOOR_KEEP_OUT: f32 = 1.0;
/// Highest surface that receives objects: higher ones are out of the 1.31 m camera's view (m).
const MAX_SURFACE_Z: f32 = 1.5;
/// Navigable area each room must open onto the main region with, in cells.
const MIN_ROOM_CELLS: usize = 200;
/// Attempts before giving up on a home.
const MAX_ATTEMPTS: u32 = 32;

/// Homes per split (TASK.md section 3, the paper's protocol).
pub fn homes_in_split(split: Split) -> u32 {
    match split {
        Split::Train => 38,
        Split::Val => 12,
    }
}

/// The seed of (split, index, attempt) for the current generator version (splitmix64 mixing).
pub fn home_seed(split: Split, index: u32, attempt: u32) -> u64 {
    let tag = match split {
        Split::Train => 0x7472_6169_6e00_0000u64,
        Split::Val => 0x7661_6c00_0000_0000u64,
    };
    splitmix64(tag ^ ((GENERATOR_VERSION as u64) << 40) ^ ((index as u64) << 8) ^ attempt as u64)
}

/// Generates home `index` of `split`.
pub fn generate_home(split: Split, index: u32, config: &SimConfig) -> SimResult<Home> {
    let count = homes_in_split(split);
    if index >= count {
        return Err(SimError::HomeOutOfRange {
            split: split.name().into(),
            index,
            count,
        });
    }
    for attempt in 0..MAX_ATTEMPTS {
        let seed = home_seed(split, index, attempt);
        if let Some(home) = try_generate(split, index, seed, config) {
            return Ok(home);
        }
    }
    Err(SimError::Generation {
        split: split.name().into(),
        index,
        attempts: MAX_ATTEMPTS,
    })
}

/// Generates a home from an explicit seed, or `None` when this seed's draw is rejected (a room
/// cut off, no doors). `generate_home` walks attempts of the home's seed stream through this.
pub fn try_generate(split: Split, index: u32, seed: u64, config: &SimConfig) -> Option<Home> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let plan = generate_floor_plan(&mut rng)?;
    let mut scene = Scene::new();
    add_walls(&mut scene, &plan, &mut rng);
    let mut receptacles = Vec::new();
    for (room_index, room) in plan.rooms.iter().enumerate() {
        furnish_room(
            &mut scene,
            &mut receptacles,
            &plan,
            room_index,
            room,
            &mut rng,
        );
    }
    let objects = place_objects(&mut scene, &receptacles, &plan.rooms, &mut rng);
    // After the last draw of the layout's stream: appearance is hashed, not drawn.
    paint_materials(&mut scene, seed);
    scene.seed = seed;
    let nav = NavGrid::build(
        &scene,
        &[plan.footprint],
        config.nav.cell_m,
        config.nav.agent_radius_m,
        config.nav.agent_height_m,
    );
    let main_component = validate_rooms(&nav, &plan.rooms)?;
    let mut home = Home {
        split,
        index: HomeIndex(index),
        seed,
        plan,
        scene,
        receptacles,
        objects,
        viewpoints: Vec::new(),
        nav,
        main_component,
    };
    home.viewpoints = compute_viewpoints(&home, &config.episode);
    Some(home)
}

fn add_walls(scene: &mut Scene, plan: &FloorPlan, rng: &mut impl Rng) {
    for w in &plan.walls {
        let id = scene.add_instance(Instance {
            kind: InstanceKind::Wall,
            color: scaled(WALL_COLOR, rng.random_range(0.9..1.05)),
            texture_freq: 1.0,
        });
        scene.add_solid(id, Shape::Cuboid(*w));
    }
}

/// The main navigable region (largest component), if every room opens onto it.
fn validate_rooms(nav: &NavGrid, rooms: &[Room]) -> Option<u32> {
    let main = nav.largest_component()?;
    let g = &nav.geometry;
    for room in rooms {
        let cells = (0..g.len())
            .filter(|&i| {
                nav.component[i] == main && room.rect.contains(g.center(i / g.cols, i % g.cols))
            })
            .count();
        if cells < MIN_ROOM_CELLS {
            return None;
        }
    }
    Some(main)
}

/// One entry of a room's furnishing list.
struct Item {
    category: &'static str,
    probability: f64,
    max_count: u32,
    layout: Layout,
}

#[derive(Clone, Copy, PartialEq)]
enum Layout {
    /// Back against a wall.
    Wall,
    /// Free-standing.
    Center,
    /// Free-standing with chairs around it.
    CenterWithChairs,
    /// Against a wall with one chair in front (a desk).
    WallWithChair,
    /// A kitchen counter run with a sink unit in it.
    CounterRun,
}

fn item(category: &'static str, probability: f64, max_count: u32, layout: Layout) -> Item {
    Item {
        category,
        probability,
        max_count,
        layout,
    }
}

fn furnishing(kind: RoomKind) -> Vec<Item> {
    use Layout::*;
    match kind {
        RoomKind::Living => vec![
            item("couch", 1.0, 1, Wall),
            item("table", 0.9, 1, Center),
            item("stand", 0.7, 1, Wall),
            item("shelves", 0.8, 2, Wall),
            item("cabinet", 0.4, 1, Wall),
            item("chair", 0.4, 2, Center),
            item("trunk", 0.3, 1, Wall),
            item("bench", 0.2, 1, Wall),
        ],
        RoomKind::Kitchen => vec![
            item("counter", 1.0, 1, CounterRun),
            item("counter", 0.4, 1, Wall),
            item("cabinet", 0.5, 1, Wall),
            item("table", 0.5, 1, CenterWithChairs),
            item("stool", 0.4, 2, Center),
            item("serving_cart", 0.4, 1, Wall),
            item("washer_dryer", 0.3, 1, Wall),
            item("shelves", 0.3, 1, Wall),
        ],
        RoomKind::Dining => vec![
            item("table", 1.0, 1, CenterWithChairs),
            item("cabinet", 0.6, 1, Wall),
            item("serving_cart", 0.5, 1, Wall),
            item("shelves", 0.4, 1, Wall),
            item("bench", 0.3, 1, Wall),
        ],
        RoomKind::Bedroom => vec![
            item("bed", 1.0, 1, Wall),
            item("stand", 0.9, 2, Wall),
            item("wardrobe", 0.6, 1, Wall),
            item("chest_of_drawers", 0.7, 1, Wall),
            item("table", 0.3, 1, WallWithChair),
            item("shelves", 0.4, 1, Wall),
            item("hamper", 0.3, 1, Wall),
            item("trunk", 0.3, 1, Wall),
        ],
        RoomKind::Bathroom => vec![
            item("toilet", 1.0, 1, Wall),
            item("sink", 1.0, 1, Wall),
            item("bathtub", 0.6, 1, Wall),
            item("cabinet", 0.4, 1, Wall),
            item("hamper", 0.4, 1, Wall),
            item("washer_dryer", 0.3, 1, Wall),
            item("shelves", 0.3, 1, Wall),
        ],
        RoomKind::Office => vec![
            item("table", 1.0, 1, WallWithChair),
            item("shelves", 0.9, 2, Wall),
            item("filing_cabinet", 0.8, 1, Wall),
            item("cabinet", 0.4, 1, Wall),
            item("stand", 0.3, 1, Wall),
            item("chair", 0.3, 1, Center),
        ],
        RoomKind::Hallway => vec![
            item("shoe_rack", 0.7, 1, Wall),
            item("bench", 0.5, 1, Wall),
            item("stand", 0.4, 1, Wall),
            item("cabinet", 0.3, 1, Wall),
            item("shelves", 0.2, 1, Wall),
        ],
    }
}

fn cat(name: &str) -> ReceptacleCategory {
    // Only names of the OVMM receptacle list are used in `furnishing`; a test checks them all.
    ReceptacleCategory::from_name(name)
        .unwrap_or_else(|| panic!("{name} is not an OVMM receptacle"))
}

fn opposite(f: Facing) -> Facing {
    match f {
        Facing::PosX => Facing::NegX,
        Facing::NegX => Facing::PosX,
        Facing::PosY => Facing::NegY,
        Facing::NegY => Facing::PosY,
    }
}

/// Where a room's furniture groups stand, with the free zones they must respect.
struct RoomLayout {
    interior: Rect,
    occupied: Vec<Rect>,
    keep_out: Vec<Rect>,
}

impl RoomLayout {
    fn fits(&self, r: &Rect) -> bool {
        self.interior.contains_rect(r)
            && !self.keep_out.iter().any(|k| k.overlaps(r))
            && self
                .occupied
                .iter()
                .all(|o| rect_gap(o, r) >= FURNITURE_GAP)
    }

    /// A footprint of `width` x `depth` (m) with its back against a random wall, if one fits.
    fn find_wall_spot(&self, width: f32, depth: f32, rng: &mut impl Rng) -> Option<Placement> {
        for _ in 0..30 {
            let facing = Facing::ALL[rng.random_range(0..4)];
            let size = facing.footprint_size(width, depth);
            let i = &self.interior;
            let free = i.size() - size;
            if free.x < 0.0 || free.y < 0.0 {
                continue;
            }
            let mut min = i.min
                + Vec2::new(
                    rng.random_range(0.0..=free.x),
                    rng.random_range(0.0..=free.y),
                );
            match facing {
                Facing::PosX => min.x = i.min.x,
                Facing::NegX => min.x = i.max.x - size.x,
                Facing::PosY => min.y = i.min.y,
                Facing::NegY => min.y = i.max.y - size.y,
            }
            let rect = Rect::new(min, min + size);
            if self.fits(&rect) {
                return Some(Placement { rect, facing });
            }
        }
        None
    }

    /// A free-standing footprint at least 0.8 m from the walls, if one fits.
    fn find_center_spot(&self, width: f32, depth: f32, rng: &mut impl Rng) -> Option<Placement> {
        let inner = self.interior.grown(-0.8);
        for _ in 0..30 {
            let facing = Facing::ALL[rng.random_range(0..4)];
            let size = facing.footprint_size(width, depth);
            let free = inner.size() - size;
            if free.x < 0.0 || free.y < 0.0 {
                continue;
            }
            let min = inner.min
                + Vec2::new(
                    rng.random_range(0.0..=free.x),
                    rng.random_range(0.0..=free.y),
                );
            let rect = Rect::new(min, min + size);
            if self.fits(&rect) {
                return Some(Placement { rect, facing });
            }
        }
        None
    }
}

fn rect_gap(a: &Rect, b: &Rect) -> f32 {
    let dx = (a.min.x - b.max.x).max(b.min.x - a.max.x).max(0.0);
    let dy = (a.min.y - b.max.y).max(b.min.y - a.max.y).max(0.0);
    (dx * dx + dy * dy).sqrt()
}

fn furnish_room(
    scene: &mut Scene,
    out: &mut Vec<Receptacle>,
    plan: &FloorPlan,
    room_index: usize,
    room: &Room,
    rng: &mut impl Rng,
) {
    let keep_out = plan
        .doors
        .iter()
        .filter(|d| d.rooms.0 == room_index || d.rooms.1 == room_index)
        .map(|d| d.keep_out(DOOR_KEEP_OUT, 0.3))
        .collect();
    let mut layout = RoomLayout {
        interior: room.interior(crate::floor_plan::WALL_THICKNESS),
        occupied: Vec::new(),
        keep_out,
    };
    for it in furnishing(room.kind) {
        for _ in 0..it.max_count {
            if !rng.random_bool(it.probability) {
                continue;
            }
            let c = cat(it.category);
            let dims = sample_dims(c, room.kind, rng);
            let mut add = |scene: &mut Scene,
                           c: ReceptacleCategory,
                           p: &Placement,
                           dims: Vec3,
                           rng: &mut ChaCha8Rng| {
                let model = build_receptacle(c, p, dims, rng);
                push_receptacle(scene, out, c, room_index, p.rect, model, rng);
            };
            let mut sub = ChaCha8Rng::seed_from_u64(rng.random());
            match it.layout {
                Layout::Wall | Layout::Center => {
                    let spot = if matches!(it.layout, Layout::Wall) {
                        layout.find_wall_spot(dims.x, dims.y, rng)
                    } else {
                        layout.find_center_spot(dims.x, dims.y, rng)
                    };
                    if let Some(p) = spot {
                        add(scene, c, &p, dims, &mut sub);
                        layout.occupied.push(p.rect);
                    }
                }
                Layout::CenterWithChairs => {
                    let chair = 0.5;
                    if let Some(g) = layout.find_center_spot(dims.x, dims.y + 2.0 * chair, rng) {
                        let table = Placement {
                            rect: g.local_rect(0.0, dims.x, chair, chair + dims.y),
                            facing: g.facing,
                        };
                        add(scene, c, &table, dims, &mut sub);
                        let per_side = ((dims.x / 0.6).floor() as usize).clamp(1, 3);
                        for k in 0..per_side {
                            let u = (k as f32 + 0.5) * dims.x / per_side as f32 - 0.225;
                            for (v0, facing) in
                                [(0.0, g.facing), (chair + dims.y + 0.05, opposite(g.facing))]
                            {
                                let p = Placement {
                                    rect: g.local_rect(u, u + 0.45, v0, v0 + 0.45),
                                    facing,
                                };
                                let cd = sample_dims(cat("chair"), room.kind, &mut sub);
                                add(scene, cat("chair"), &p, cd, &mut sub);
                            }
                        }
                        layout.occupied.push(g.rect);
                    }
                }
                Layout::WallWithChair => {
                    let chair = 0.5;
                    if let Some(g) = layout.find_wall_spot(dims.x, dims.y + chair, rng) {
                        let desk = Placement {
                            rect: g.local_rect(0.0, dims.x, 0.0, dims.y),
                            facing: g.facing,
                        };
                        add(scene, c, &desk, dims, &mut sub);
                        let u = 0.5 * dims.x - 0.225;
                        let p = Placement {
                            rect: g.local_rect(u, u + 0.45, dims.y + 0.05, dims.y + 0.5),
                            facing: opposite(g.facing),
                        };
                        let cd = sample_dims(cat("chair"), room.kind, &mut sub);
                        add(scene, cat("chair"), &p, cd, &mut sub);
                        layout.occupied.push(g.rect);
                    }
                }
                Layout::CounterRun => {
                    if let Some(g) = layout.find_wall_spot(dims.x, dims.y, rng) {
                        let sink_w = sub.random_range(0.6..=0.8);
                        let u0 = sub.random_range(0.2..=(dims.x - sink_w - 0.2).max(0.2));
                        let sink_dims = Vec3::new(sink_w, dims.y, dims.z - 0.04);
                        let left = Vec3::new(u0, dims.y, dims.z);
                        let right = Vec3::new(dims.x - u0 - sink_w, dims.y, dims.z);
                        let pl = Placement {
                            rect: g.local_rect(0.0, u0, 0.0, dims.y),
                            facing: g.facing,
                        };
                        let ps = Placement {
                            rect: g.local_rect(u0, u0 + sink_w, 0.0, dims.y),
                            facing: g.facing,
                        };
                        let pr = Placement {
                            rect: g.local_rect(u0 + sink_w, dims.x, 0.0, dims.y),
                            facing: g.facing,
                        };
                        add(scene, c, &pl, left, &mut sub);
                        add(scene, cat("sink"), &ps, sink_dims, &mut sub);
                        if right.x > 0.05 {
                            add(scene, c, &pr, right, &mut sub);
                        }
                        layout.occupied.push(g.rect);
                    }
                }
            }
        }
    }
}

fn push_receptacle(
    scene: &mut Scene,
    out: &mut Vec<Receptacle>,
    category: ReceptacleCategory,
    room: usize,
    footprint: Rect,
    model: ReceptacleModel,
    rng: &mut impl Rng,
) {
    let id = scene.add_instance(Instance {
        kind: InstanceKind::Receptacle(category),
        color: scaled(receptacle_color(category), rng.random_range(0.85..1.15)),
        texture_freq: rng.random_range(3.0..8.0),
    });
    for part in model.parts {
        scene.add_solid(id, part);
    }
    out.push(Receptacle {
        id,
        category,
        room,
        footprint,
        surfaces: model.surfaces,
    });
}

/// Objects on every surface low enough to be seen: up to six per surface by its area, the
/// category drawn with a threefold preference for the room's usual objects.
fn place_objects(
    scene: &mut Scene,
    receptacles: &[Receptacle],
    rooms: &[Room],
    rng: &mut impl Rng,
) -> Vec<PlacedObject> {
    let mut objects = Vec::new();
    for (ri, rec) in receptacles.iter().enumerate() {
        let room = rooms[rec.room].kind;
        for (si, s) in rec.surfaces.iter().enumerate() {
            if s.z > MAX_SURFACE_Z || s.rect.area() < 0.02 {
                continue;
            }
            let max_n = ((s.rect.area() / 0.12).round() as u32).clamp(1, 6);
            let n = rng.random_range(0..=max_n);
            let mut taken: Vec<Rect> = Vec::new();
            for _ in 0..n {
                let spec = pick_spec(room, rng);
                let Some((shape, footprint, h)) = fit_object(spec, s, &taken, rng) else {
                    continue;
                };
                let category = spec.category();
                let id = scene.add_instance(Instance {
                    kind: InstanceKind::Object(category),
                    color: scaled(object_color(category), rng.random_range(0.85..1.1)),
                    texture_freq: rng.random_range(8.0..30.0),
                });
                scene.add_solid(id, shape);
                taken.push(footprint);
                objects.push(PlacedObject {
                    id,
                    category,
                    receptacle: ri,
                    surface: si,
                    center: footprint.center().extend(s.z + 0.5 * h),
                    footprint,
                    height: h,
                });
            }
        }
    }
    objects
}

fn pick_spec(room: RoomKind, rng: &mut impl Rng) -> &'static ObjectSpec {
    let weight = |o: &ObjectSpec| if o.rooms.contains(&room) { 3 } else { 1 };
    let total: u32 = OBJECT_CATALOG.iter().map(weight).sum();
    let mut k = rng.random_range(0..total);
    for o in OBJECT_CATALOG {
        if k < weight(o) {
            return o;
        }
        k -= weight(o);
    }
    &OBJECT_CATALOG[0]
}

/// Draws the object's size and a spot on the surface clear of `taken`; `None` when it does not fit.
fn fit_object(
    spec: &ObjectSpec,
    s: &crate::furniture::Surface,
    taken: &[Rect],
    rng: &mut impl Rng,
) -> Option<(Shape, Rect, f32)> {
    let mut size = spec.size.map(|v| v * rng.random_range(0.85..1.15));
    let largest = size.iter().copied().fold(0.0, f32::max);
    if largest > 0.30 {
        size = size.map(|v| v * 0.30 / largest);
    }
    if spec.shape == ObjectShape::Box && rng.random_bool(0.5) {
        size.swap(0, 1);
    }
    let [w, d, h] = size;
    if h > s.clearance - 0.01 {
        return None;
    }
    let free = s.rect.grown(-0.01);
    let room = free.size() - Vec2::new(w, d);
    if room.x < 0.0 || room.y < 0.0 {
        return None;
    }
    for _ in 0..10 {
        let min = free.min
            + Vec2::new(
                rng.random_range(0.0..=room.x),
                rng.random_range(0.0..=room.y),
            );
        let fp = Rect::new(min, min + Vec2::new(w, d));
        if taken.iter().any(|t| t.grown(0.02).overlaps(&fp)) {
            continue;
        }
        let shape = match spec.shape {
            ObjectShape::Box => Shape::Cuboid(Cuboid::on_rect(fp, s.z, s.z + h)),
            ObjectShape::Cylinder => Shape::Cylinder(Cylinder {
                center: fp.center(),
                radius: 0.5 * w.min(d),
                z0: s.z,
                z1: s.z + h,
            }),
        };
        return Some((shape, fp, h));
    }
    None
}

/// All categories the generator can produce (for documentation and statistics).
pub fn object_categories_used() -> Vec<ObjectCategory> {
    OBJECT_CATALOG.iter().map(|o| o.category()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn furnishing_lists_use_ovmm_receptacles_and_cover_all_21() {
        let kinds = [
            RoomKind::Living,
            RoomKind::Kitchen,
            RoomKind::Dining,
            RoomKind::Bedroom,
            RoomKind::Bathroom,
            RoomKind::Office,
            RoomKind::Hallway,
        ];
        let mut seen: Vec<&str> = kinds
            .iter()
            .flat_map(|&k| furnishing(k))
            .map(|i| i.category)
            .collect();
        seen.extend(["chair", "sink"]);
        for name in &seen {
            assert!(ReceptacleCategory::from_name(name).is_some(), "{name}");
        }
        for c in ReceptacleCategory::all() {
            assert!(seen.contains(&c.name()), "{} is never placed", c.name());
        }
    }
}

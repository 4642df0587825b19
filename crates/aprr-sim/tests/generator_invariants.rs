//! Properties of generated homes over many seeds: rooms reachable, nothing overlapping, objects
//! supported by their receptacles, viewpoints as OVMM defines them; and the val episodes' starts.

use aprr_sim::{
    GeodesicField, Home, HomeLibrary, InstanceKind, SimConfig, WALL_THICKNESS, homes_in_split,
    try_generate, val_episodes,
};
use aprr_types::{ReceptacleCategory, Split};
use glam::Vec2;
use proptest::prelude::*;

fn check_home(h: &Home, c: &SimConfig) {
    let plan = &h.plan;
    assert!(
        (4..=10).contains(&plan.rooms.len()),
        "{} rooms",
        plan.rooms.len()
    );
    assert!(
        (100.0..=300.0).contains(&h.area_m2()),
        "area {}",
        h.area_m2()
    );
    for d in &plan.doors {
        assert!(
            (0.9..=1.2 + 1e-4).contains(&d.width()),
            "door {}",
            d.width()
        );
    }
    // Every room is reachable: a flood fill over navigable cells from one cell reaches them all.
    let g = &h.nav.geometry;
    let start = (0..g.len())
        .find(|&i| h.nav.navigable[i])
        .expect("some navigable cell");
    let mut reached = vec![false; g.len()];
    let mut stack = vec![start];
    reached[start] = true;
    while let Some(i) = stack.pop() {
        for j in g.neighbors4(i) {
            if h.nav.navigable[j] && !reached[j] {
                reached[j] = true;
                stack.push(j);
            }
        }
    }
    let reached_main = (0..g.len()).filter(|&i| reached[i]).count();
    let main = (0..g.len())
        .filter(|&i| h.nav.component[i] == h.main_component)
        .count();
    let (component_of_start, room_seen) = (h.nav.component[start], |room: &aprr_sim::Room| {
        (0..g.len()).any(|i| {
            h.nav.component[i] == h.main_component
                && room.rect.contains(g.center(i / g.cols, i % g.cols))
        })
    });
    if component_of_start == h.main_component {
        assert_eq!(reached_main, main);
    }
    for room in &plan.rooms {
        assert!(room_seen(room), "room {:?} is not reachable", room.kind);
    }
    // Furniture: inside its room, clear of other furniture.
    for (i, a) in h.receptacles.iter().enumerate() {
        let interior = plan.rooms[a.room].interior(WALL_THICKNESS).grown(1e-3);
        assert!(
            interior.contains_rect(&a.footprint),
            "{} leaves its room",
            a.category
        );
        for b in &h.receptacles[i + 1..] {
            assert!(
                !a.footprint.grown(-1e-3).overlaps(&b.footprint),
                "{} overlaps {}",
                a.category,
                b.category
            );
        }
    }
    // Objects: 5-30 cm, resting on their receptacle's surface, inside it, clear of each other.
    for (i, o) in h.objects.iter().enumerate() {
        let s = h.receptacles[o.receptacle].surfaces[o.surface];
        let largest = o.footprint.size().max_element().max(o.height);
        assert!(
            (0.05..=0.30 + 1e-4).contains(&largest),
            "object size {largest}"
        );
        assert!(
            (o.center.z - 0.5 * o.height - s.z).abs() < 1e-4,
            "object floats or sinks"
        );
        assert!(
            s.rect.grown(1e-4).contains_rect(&o.footprint),
            "object overhangs its surface"
        );
        assert!(
            o.height <= s.clearance,
            "object taller than its shelf level"
        );
        assert!(
            matches!(h.scene.instance(o.id).unwrap().kind, InstanceKind::Object(c) if c == o.category)
        );
        for p in &h.objects[i + 1..] {
            if p.receptacle == o.receptacle && p.surface == o.surface {
                assert!(!o.footprint.overlaps(&p.footprint), "objects overlap");
            }
        }
    }
    // Viewpoints: navigable in the main region, on the 0.15 m grid, within 1 m, covering >= 0.001.
    let e = &c.episode;
    for (o, vps) in h.objects.iter().zip(&h.viewpoints) {
        for v in vps {
            assert_eq!(h.nav.component_at(v.position), Some(h.main_component));
            assert!(
                (v.position - o.center.truncate()).length() <= e.viewpoint_max_distance_m + 1e-5
            );
            assert!(v.coverage >= e.viewpoint_min_coverage);
            let k = v.position / e.viewpoint_grid_m;
            assert!(
                (k - k.round()).abs().max_element() < 1e-3,
                "off the 0.15 m grid"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    #[test]
    fn generated_homes_satisfy_the_invariants(seed in any::<u64>()) {
        let c = SimConfig::default();
        if let Some(h) = try_generate(Split::Train, 0, seed, &c) {
            check_home(&h, &c);
        }
    }
}

#[test]
fn the_splits_use_all_receptacle_and_30_object_categories() {
    let library = HomeLibrary::new(SimConfig::default());
    let mut recs = std::collections::BTreeSet::new();
    let mut objs = std::collections::BTreeSet::new();
    for split in [Split::Train, Split::Val] {
        for k in 0..homes_in_split(split) {
            let h = library.get(split, k).unwrap();
            check_home(&h, library.config());
            recs.extend(h.receptacles.iter().map(|r| r.category));
            objs.extend(h.objects.iter().map(|o| o.category));
        }
    }
    assert_eq!(recs.len(), ReceptacleCategory::COUNT);
    assert!(objs.len() >= 30, "{} object categories", objs.len());
}

#[test]
fn every_val_episode_starts_far_from_and_connected_to_a_viewpoint() {
    let library = HomeLibrary::new(SimConfig::default());
    let episodes = val_episodes(&library).unwrap();
    assert_eq!(episodes.len(), 400);
    let mut d: Vec<f32> = episodes
        .iter()
        .map(|e| {
            let h = library.get(e.split, e.home.0).unwrap();
            let g = aprr_sim::EpisodeGeometry::for_episode(&h, e).unwrap();
            let sources: Vec<Vec2> = g.viewpoints.iter().map(|v| v.viewpoint.position).collect();
            let field = GeodesicField::compute(&h.nav, &sources);
            let d = field.distance_at(Vec2::new(e.start.x, e.start.y));
            assert!(d.is_finite() && d >= 3.0 - 0.05, "episode {}: {d} m", e.id);
            d
        })
        .collect();
    d.sort_by(f32::total_cmp);
    assert!(d[200] >= 5.0, "median start distance {}", d[200]);
    let homes: std::collections::BTreeSet<_> = episodes.iter().map(|e| e.home).collect();
    assert_eq!(homes.len(), 12);
}

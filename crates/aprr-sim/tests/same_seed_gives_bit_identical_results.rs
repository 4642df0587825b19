//! Determinism: the same (split, index, generator version) gives a bit-identical home, the same
//! val episodes, and the same observations for the same actions.

use aprr_sim::{Env, Home, HomeLibrary, Shape, SimConfig, generate_home, val_episodes};
use aprr_types::{Action, Split};
use std::collections::hash_map::DefaultHasher;
use std::hash::{Hash, Hasher};
use std::sync::Arc;

fn hash_home(h: &Home) -> u64 {
    let mut s = DefaultHasher::new();
    for solid in &h.scene.solids {
        solid.instance.hash(&mut s);
        let b = solid.shape.aabb();
        for v in b.min.to_array().into_iter().chain(b.max.to_array()) {
            v.to_bits().hash(&mut s);
        }
        matches!(solid.shape, Shape::Cylinder(_)).hash(&mut s);
    }
    for o in &h.objects {
        (o.id, o.category, o.receptacle, o.surface).hash(&mut s);
    }
    for vps in &h.viewpoints {
        for v in vps {
            (
                v.position.x.to_bits(),
                v.position.y.to_bits(),
                v.yaw.to_bits(),
                v.coverage.to_bits(),
            )
                .hash(&mut s);
        }
    }
    h.nav.navigable.hash(&mut s);
    s.finish()
}

#[test]
fn homes_are_a_pure_function_of_split_and_index() {
    let c = SimConfig::default();
    for (split, k) in [(Split::Val, 0), (Split::Val, 7), (Split::Train, 21)] {
        let a = generate_home(split, k, &c).unwrap();
        let b = generate_home(split, k, &c).unwrap();
        assert_eq!(hash_home(&a), hash_home(&b), "{split} {k}");
    }
    let a = generate_home(Split::Val, 1, &c).unwrap();
    let b = generate_home(Split::Val, 2, &c).unwrap();
    assert_ne!(hash_home(&a), hash_home(&b), "different homes differ");
}

fn rollout(library: Arc<HomeLibrary>, episode: &aprr_sim::Episode) -> u64 {
    let mut env = Env::new(library);
    let mut s = DefaultHasher::new();
    env.reset(episode).unwrap();
    let actions = [
        Action::MoveForward,
        Action::TurnLeft,
        Action::MoveForward,
        Action::TurnRight,
        Action::MoveForward,
    ];
    for k in 0..60 {
        let r = env.step(actions[(k * 7 + k / 3) % actions.len()]).unwrap();
        r.observation.rgb.data.hash(&mut s);
        for d in &r.observation.depth.data {
            d.to_bits().hash(&mut s);
        }
        r.observation.gps.map(f32::to_bits).hash(&mut s);
        r.privileged.geodesic_to_viewpoint.to_bits().hash(&mut s);
        r.privileged.collisions.hash(&mut s);
    }
    env.ground_truth().unwrap().instances.data.hash(&mut s);
    s.finish()
}

#[test]
fn episodes_and_observations_are_bit_identical() {
    let a = Arc::new(HomeLibrary::new(SimConfig::default()));
    let b = Arc::new(HomeLibrary::new(SimConfig::default()));
    let ea = val_episodes(&a).unwrap();
    let eb = val_episodes(&b).unwrap();
    assert_eq!(ea, eb);
    for e in [&ea[0], &ea[123], &ea[399]] {
        assert_eq!(
            rollout(a.clone(), e),
            rollout(b.clone(), e),
            "episode {}",
            e.id
        );
    }
}

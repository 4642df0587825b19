//! `Env::set_rgb(false)` (no shading, for consumers that never read colour) leaves every
//! observation's depth, every frame's instance ids and every measurement as they are with colour,
//! bit for bit; only `rgb` is black, at its usual size.

use aprr_sim::{Env, HomeLibrary, Privileged, SimConfig, val_episodes};
use aprr_types::Action;
use std::sync::Arc;

/// What one step shows: depth bits, instance ids, privileged measurements, and the colour.
type Step = (Vec<u32>, Vec<u32>, Privileged, Vec<u8>);

fn rollout(env: &mut Env, episode: &aprr_sim::Episode) -> Vec<Step> {
    env.reset(episode).unwrap();
    let actions = [
        Action::MoveForward,
        Action::TurnLeft,
        Action::MoveForward,
        Action::TurnRight,
    ];
    (0..40)
        .map(|k| {
            let r = env.step(actions[(k * 5 + k / 3) % actions.len()]).unwrap();
            let depth = r
                .observation
                .depth
                .data
                .iter()
                .map(|d| d.to_bits())
                .collect();
            let (privileged, rgb) = (r.privileged, r.observation.rgb.data.clone());
            let ids = env.ground_truth().unwrap().instances.data.iter();
            (depth, ids.map(|i| i.0).collect(), privileged, rgb)
        })
        .collect()
}

#[test]
fn depth_instances_and_measurements_are_the_same_without_colour() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let episodes = val_episodes(&library).unwrap();
    for episode in [&episodes[0], &episodes[57]] {
        let with = rollout(&mut Env::new(library.clone()), episode);
        let mut env = Env::new(library.clone());
        env.set_rgb(false);
        assert!(!env.rgb());
        let without = rollout(&mut env, episode);
        for (k, (a, b)) in with.iter().zip(&without).enumerate() {
            assert_eq!((&a.0, &a.1, &a.2), (&b.0, &b.1, &b.2), "step {k}");
            assert_eq!(a.3.len(), b.3.len(), "step {k}: the colour keeps its size");
            assert!(a.3.iter().any(|&c| c != 0), "step {k}: shaded with colour");
            assert!(b.3.iter().all(|&c| c == 0), "step {k}: black without");
        }
    }
}

#[test]
fn switching_colour_off_mid_episode_blackens_the_current_observation() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let episodes = val_episodes(&library).unwrap();
    let mut env = Env::new(library);
    let obs = env.reset(&episodes[3]).unwrap();
    assert!(obs.rgb.data.iter().any(|&c| c != 0));
    env.set_rgb(false);
    assert!(env.observation().unwrap().rgb.data.iter().all(|&c| c == 0));
    let r = env.step(Action::TurnLeft).unwrap();
    assert!(r.observation.rgb.data.iter().all(|&c| c == 0));
    env.set_rgb(true);
    let r = env.step(Action::TurnLeft).unwrap();
    assert!(r.observation.rgb.data.iter().any(|&c| c != 0));
}

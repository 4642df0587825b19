//! Checkpoints: a round trip gives bit-identical outputs, the same model gives the same bytes; corrupt, wrong-version and wrong-shape
//! files are clear errors, not panics.

use aprr_policy::burn::prelude::*;
use aprr_policy::{
    ActorCritic, CheckpointMeta, NetConfig, ObsBatch, Policy, PolicyError, load_checkpoint,
    save_checkpoint,
};
use std::path::PathBuf;

/// A checkpoint path in a scratch folder that is removed when the returned guard drops.
fn tmp() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("model.safetensors");
    (dir, path)
}

fn meta(net: NetConfig) -> CheckpointMeta {
    CheckpointMeta {
        net,
        env_steps: 1234,
        updates: 7,
        note: "test".into(),
    }
}

fn batch(config: &NetConfig, n: usize) -> ObsBatch {
    let mut b = ObsBatch::zeros(config, n);
    for (i, v) in b.image.iter_mut().enumerate() {
        *v = ((i * 37) % 101) as f32 / 101.0;
    }
    b.pose
        .iter_mut()
        .enumerate()
        .for_each(|(i, v)| *v = i as f32 * 0.1);
    b.object = (0..n as i64).collect();
    b.receptacle = (0..n as i64).map(|i| i % 21).collect();
    b.prev_action = (0..n as i64).map(|i| i % 5).collect();
    b
}

fn outputs(policy: &Policy, obs: &ObsBatch) -> Vec<f32> {
    let mut state = policy.initial_state(obs.n);
    let keep = vec![1.0; obs.n];
    let mut all = Vec::new();
    for _ in 0..3 {
        let s = policy.step(obs, &mut state, &keep).unwrap();
        all.extend(s.probs);
        all.extend(s.values);
    }
    all
}

#[test]
fn round_trip_is_bit_identical() {
    let config = NetConfig::default();
    let device = Device::flex();
    device.seed(3);
    let model = ActorCritic::new(&config, &device);
    let (_scratch, path) = tmp();
    save_checkpoint(&path, &model, &meta(config.clone())).unwrap();
    let (loaded, m) = load_checkpoint(&path, &device).unwrap();
    assert_eq!(m, meta(config.clone()));
    let obs = batch(&config, 3);
    let a = outputs(&Policy::new(&model, config.clone()), &obs);
    let b = outputs(&Policy::new(&loaded, config), &obs);
    assert_eq!(
        a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    let (policy, _) = Policy::from_checkpoint(&path).unwrap();
    assert_eq!(outputs(&policy, &obs), a);
}

#[test]
fn the_same_model_saved_twice_gives_the_same_bytes() {
    // The store collects the metadata in a hash map, whose order differs from one map to the
    // next: the file is written with its metadata in sorted order.
    let config = NetConfig::default();
    let device = Device::flex();
    device.seed(5);
    let model = ActorCritic::new(&config, &device);
    let (_scratch, path) = tmp();
    let files: Vec<Vec<u8>> = (0..4)
        .map(|_| {
            save_checkpoint(&path, &model, &meta(config.clone())).unwrap();
            std::fs::read(&path).unwrap()
        })
        .collect();
    assert!(files.windows(2).all(|w| w[0] == w[1]));
    let (_, m) = load_checkpoint(&path, &device).unwrap();
    assert_eq!(m, meta(config));
}

#[test]
fn a_map_branch_round_trips_too() {
    let config = NetConfig {
        map_size: 16,
        ..NetConfig::default()
    };
    let device = Device::flex();
    let model = ActorCritic::new(&config, &device);
    let (_scratch, path) = tmp();
    save_checkpoint(&path, &model, &meta(config.clone())).unwrap();
    let (loaded, _) = load_checkpoint(&path, &device).unwrap();
    let obs = batch(&config, 2);
    assert_eq!(
        outputs(&Policy::new(&model, config.clone()), &obs),
        outputs(&Policy::new(&loaded, config), &obs)
    );
}

fn checkpoint_error(path: &std::path::Path) -> String {
    match load_checkpoint(path, &Device::flex()) {
        Err(e @ (PolicyError::Checkpoint { .. } | PolicyError::Io { .. })) => e.to_string(),
        Err(e) => panic!("unexpected error kind: {e}"),
        Ok(_) => panic!("{} loaded", path.display()),
    }
}

#[test]
fn corrupt_missing_and_mismatched_files_are_clear_errors() {
    let config = NetConfig::default();
    let device = Device::flex();
    let model = ActorCritic::new(&config, &device);
    let (_scratch, path) = tmp();

    std::fs::write(&path, b"not a checkpoint at all").unwrap();
    assert!(checkpoint_error(&path).contains("not a safetensors file"));

    let missing = path.with_file_name("missing.safetensors");
    assert!(checkpoint_error(&missing).contains("missing.safetensors"));

    // A truncated file: the header parses, the tensors are cut off.
    save_checkpoint(&path, &model, &meta(config.clone())).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let e = checkpoint_error(&path);
    assert!(e.contains("checkpoint"), "{e}");

    // Weights that do not fit the config the file claims (hidden 64 vs 128).
    let small = NetConfig {
        hidden: 64,
        ..NetConfig::default()
    };
    save_checkpoint(
        &path,
        &ActorCritic::new(&small, &device),
        &meta(config.clone()),
    )
    .unwrap();
    let e = checkpoint_error(&path);
    assert!(e.contains("weights do not fit net_config"), "{e}");

    // A checkpoint of another format version.
    save_checkpoint(&path, &model, &meta(config)).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    let at = bytes
        .windows(br#""aprr_format_version":"1""#.len())
        .position(|w| w == br#""aprr_format_version":"1""#)
        .expect("version in header");
    let digit = at + br#""aprr_format_version":""#.len();
    bytes[digit] = b'9';
    std::fs::write(&path, &bytes).unwrap();
    let e = checkpoint_error(&path);
    assert!(
        e.contains("aprr_format_version is `9`, expected `1`"),
        "{e}"
    );
}

#[test]
fn wrong_shaped_observations_are_errors() {
    let config = NetConfig::default();
    let policy = Policy::new(&ActorCritic::new(&config, &Device::flex()), config.clone());
    let mut obs = batch(&config, 2);
    obs.image.pop();
    let mut state = policy.initial_state(2);
    let e = policy.step(&obs, &mut state, &[1.0, 1.0]).unwrap_err();
    assert!(
        e.to_string()
            .contains("image has 7199 values, expected 7200"),
        "{e}"
    );
}

/// The shipped RL* (`models/rl_star.safetensors`) loads on its own, with its STOP head, and
/// runs: `aprr eval --agent rl` needs nothing else.
#[test]
fn the_shipped_rl_star_checkpoint_loads_with_its_stop_head() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/rl_star.safetensors");
    let (policy, meta) = Policy::from_checkpoint(&path).unwrap();
    assert!(meta.net.stop_head > 0 && meta.net.map_fields);
    assert_eq!(meta.env_steps, 200_704, "the STOP head's training steps");
    let obs = batch(&meta.net, 2);
    let mut state = policy.initial_state(2);
    let step = policy.step(&obs, &mut state, &[0.0, 0.0]).unwrap();
    assert_eq!((step.probs.len(), step.stop.len()), (8, 2));
    assert!(step.stop.iter().all(|p| (0.0..=1.0).contains(p)));
}

#[test]
fn a_checkpoint_holding_nan_weights_is_refused_naming_the_tensor() {
    let config = NetConfig::default();
    let model = ActorCritic::new(&config, &Device::flex());
    let (_scratch, path) = tmp();
    save_checkpoint(&path, &model, &meta(config)).unwrap();
    let mut bytes = std::fs::read(&path).unwrap();
    let header = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    // The first value of the data section (of some F32 tensor) becomes a NaN.
    bytes[8 + header..8 + header + 4].copy_from_slice(&f32::NAN.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let e = checkpoint_error(&path);
    assert!(e.contains("holds NaN") && e.contains("not finite"), "{e}");
    assert!(Policy::from_checkpoint(&path).is_err());
}

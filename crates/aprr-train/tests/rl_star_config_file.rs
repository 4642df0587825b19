//! `configs/rl_star.toml` states the defaults (SPEC section 7), and bad configs are clear errors.

use aprr_train::TrainConfig;
use std::path::Path;

/// The shipped config `configs/NAME`.
fn shipped(name: &str) -> TrainConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../configs")
        .join(name);
    TrainConfig::from_toml_file(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_shipped_config_equals_the_defaults() {
    assert_eq!(shipped("rl_star.toml"), TrainConfig::default());
}

#[test]
fn the_behaviour_cloning_variant_differs_only_in_bc_env_steps() {
    let c = shipped("rl_star_bc.toml");
    assert_eq!(c.bc_env_steps, 300_000);
    assert_eq!(
        TrainConfig {
            bc_env_steps: 0,
            ..c
        },
        TrainConfig::default()
    );
}

#[test]
fn the_dagger_variant_differs_only_in_its_cloning_and_budget() {
    let c = shipped("rl_star_dagger.toml");
    assert_eq!(
        (c.bc_env_steps, c.bc_expert_share_end, c.total_env_steps),
        (1_000_000, 0.0, 1_500_000)
    );
    let d = TrainConfig::default();
    assert_eq!(
        TrainConfig {
            bc_env_steps: d.bc_env_steps,
            bc_expert_share_end: d.bc_expert_share_end,
            total_env_steps: d.total_env_steps,
            ..c
        },
        d
    );
}

#[test]
fn the_map_variant_differs_from_dagger_only_in_its_map_branch_and_budget() {
    let m = shipped("rl_star_map_dagger.toml");
    let d = shipped("rl_star_dagger.toml");
    assert_eq!((m.net.map_size, m.total_env_steps), (32, 3_000_000));
    let mut net = m.net.clone();
    net.map_size = d.net.map_size;
    assert_eq!(
        TrainConfig {
            net,
            total_env_steps: d.total_env_steps,
            ..m
        },
        d
    );
}

#[test]
fn the_focused_variant_differs_from_dagger_only_in_its_weights_start_and_budget() {
    let f = shipped("rl_star_focus.toml");
    let d = shipped("rl_star_dagger.toml");
    assert_eq!(
        (f.bc_visible_weight, f.bc_stop_weight, f.bc_value_coef),
        (3.0, 2.0, 0.5)
    );
    assert_eq!((f.bc_env_steps, f.total_env_steps), (500_000, 800_000));
    assert_eq!(
        f.init_weights,
        "models/runs/rl_star_dagger/model.safetensors"
    );
    assert_eq!(
        TrainConfig {
            bc_visible_weight: d.bc_visible_weight,
            bc_stop_weight: d.bc_stop_weight,
            bc_value_coef: d.bc_value_coef,
            init_weights: d.init_weights.clone(),
            bc_env_steps: d.bc_env_steps,
            total_env_steps: d.total_env_steps,
            ..f
        },
        d
    );
}

#[test]
fn the_success_stop_variant_differs_from_the_focused_one_only_in_its_stop_labels() {
    let o = shipped("rl_star_oracle_stop.toml");
    let f = shipped("rl_star_focus.toml");
    assert!(o.bc_stop_on_success && !f.bc_stop_on_success);
    assert_eq!(
        (o.bc_visible_weight, o.bc_stop_weight, o.total_env_steps),
        (2.0, 1.0, 650_000)
    );
    assert_eq!(
        TrainConfig {
            bc_stop_on_success: false,
            bc_visible_weight: f.bc_visible_weight,
            bc_stop_weight: f.bc_stop_weight,
            total_env_steps: f.total_env_steps,
            ..o
        },
        f
    );
}

#[test]
fn the_egomotion_variant_differs_from_the_success_stop_one_in_its_pose_input_start_and_budget() {
    let e = shipped("rl_star_egomotion.toml");
    let o = shipped("rl_star_oracle_stop.toml");
    assert!(e.net.egomotion && !o.net.egomotion && e.init_weights.is_empty());
    assert_eq!((e.bc_env_steps, e.total_env_steps), (1_000_000, 1_500_000));
    let mut net = e.net.clone();
    net.egomotion = false;
    assert_eq!(
        TrainConfig {
            net,
            init_weights: o.init_weights.clone(),
            bc_env_steps: o.bc_env_steps,
            total_env_steps: o.total_env_steps,
            ..e
        },
        o
    );
}

#[test]
fn the_egocentric_map_variant_differs_from_the_egomotion_one_only_in_its_map() {
    let m = shipped("rl_star_egomap.toml");
    let e = shipped("rl_star_egomotion.toml");
    let n = &m.net;
    assert!(n.map_egocentric && n.egomotion);
    assert_eq!((n.map_size, n.map_factor), (32, 5));
    let net = aprr_policy::NetConfig {
        map_size: e.net.map_size,
        map_factor: e.net.map_factor,
        map_egocentric: false,
        ..m.net.clone()
    };
    assert_eq!(TrainConfig { net, ..m }, e);
}

/// Checks that the refresher `s` starts from committed weights, clones `steps` steps with STOP
/// labels x4, and otherwise equals `base`.
fn assert_stop_refresher_of(s: TrainConfig, base: TrainConfig, steps: u64) {
    assert_eq!((s.bc_env_steps, s.total_env_steps), (steps, steps));
    assert_eq!(s.bc_stop_weight, 4.0);
    let weights = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(&s.init_weights);
    assert!(weights.is_file(), "{}", weights.display());
    assert_eq!(
        TrainConfig {
            bc_env_steps: base.bc_env_steps,
            total_env_steps: base.total_env_steps,
            bc_stop_weight: base.bc_stop_weight,
            init_weights: base.init_weights.clone(),
            ..s
        },
        base
    );
}

#[test]
fn the_stop_refresher_differs_from_the_egocentric_map_run_in_its_start_stop_weight_and_budget() {
    assert_stop_refresher_of(
        shipped("rl_star_egomap_stop.toml"),
        shipped("rl_star_egomap.toml"),
        300_000,
    );
}

#[test]
fn the_fields_variant_differs_from_egomap_only_in_its_fields_and_budget() {
    let f = shipped("rl_star_fields.toml");
    let m = shipped("rl_star_egomap.toml");
    assert!(f.net.map_fields && !m.net.map_fields);
    assert_eq!((f.bc_env_steps, f.total_env_steps), (400_000, 400_000));
    let mut net = f.net.clone();
    net.map_fields = false;
    assert_eq!(
        TrainConfig {
            bc_env_steps: m.bc_env_steps,
            total_env_steps: m.total_env_steps,
            net,
            ..f
        },
        m
    );
}

#[test]
fn the_fields_stop_refresher_differs_from_fields_only_in_its_start_stop_weight_and_budget() {
    assert_stop_refresher_of(
        shipped("rl_star_fields_stop.toml"),
        shipped("rl_star_fields.toml"),
        100_000,
    );
}

#[test]
fn the_stop_head_variant_differs_from_fields_only_in_its_head_training() {
    let s = shipped("rl_star_fields_stophead.toml");
    let f = shipped("rl_star_fields.toml");
    assert_eq!(
        (s.stop_head_env_steps, s.total_env_steps, s.net.stop_head),
        (200_000, 200_000, 64)
    );
    assert_eq!((s.lr, s.epochs, s.bc_env_steps), (0.001, 4, 0));
    assert_eq!(
        s.init_weights,
        "models/runs/rl_star_fields/model.safetensors"
    );
    assert!(s.net.same_trunk(&f.net));
    assert_eq!(
        TrainConfig {
            stop_head_env_steps: f.stop_head_env_steps,
            total_env_steps: f.total_env_steps,
            lr: f.lr,
            epochs: f.epochs,
            bc_env_steps: f.bc_env_steps,
            init_weights: f.init_weights.clone(),
            net: f.net.clone(),
            ..s
        },
        f
    );
}

#[test]
fn bad_configs_name_the_field() {
    let dir = std::env::temp_dir().join(format!("aprr_train_cfg_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases = [
        ("minibatches = 3\n", "minibatches"),
        ("[net]\nhidden = 0\n", "net.hidden"),
        ("[task]\nperception = \"magic\"\n", "task.perception"),
        ("learning_rate = 1.0\n", "unknown field"),
        ("gamma = 1.5\n", "gamma"),
        ("bc_expert_share_end = 2.0\n", "bc_expert_share_end"),
        ("bc_visible_weight = 0.0\n", "bc_visible_weight"),
        ("bc_value_coef = -1.0\n", "bc_value_coef"),
        ("stop_head_env_steps = 10\n", "net.stop_head > 0"),
        (
            "stop_head_env_steps = 10\n[net]\nstop_head = 8\n",
            "set init_weights",
        ),
        (
            "stop_head_positive_weight = 0.0\n",
            "stop_head_positive_weight",
        ),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let p = dir.join(format!("c{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let e = TrainConfig::from_toml_file(&p).unwrap_err().to_string();
        assert!(e.contains(expected), "{text}: {e}");
        assert!(e.contains(&p.display().to_string()), "{e}");
    }
}

//! Every config under `configs/` parses and validates (train configs through their `base`
//! chains); `configs/rl_star.toml` states the defaults (TASK.md section 7); the configs of the
//! shipped model resolve to the configs its committed runs were trained with; bad configs are
//! clear errors naming the file and the field.

use aprr_agent::RuleConfig;
use aprr_map::MapFile;
use aprr_sim::SimConfig;
use aprr_sim_perception::SimDetectorConfig;
use aprr_train::TrainConfig;
use std::path::{Path, PathBuf};

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

fn train_config(path: &str) -> TrainConfig {
    let p = repo(path);
    TrainConfig::from_toml_file(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Checks one config file with the loader its name calls for.
fn check(path: &Path) -> Result<(), String> {
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let result = match name.as_str() {
        "sim.toml" => SimConfig::from_toml_file(path)
            .map(drop)
            .map_err(|e| e.to_string()),
        "map.toml" => MapFile::from_toml_file(path)
            .map(drop)
            .map_err(|e| e.to_string()),
        "rule.toml" | "uniteam.toml" => RuleConfig::from_toml_file(path)
            .map(drop)
            .map_err(|e| e.to_string()),
        "sim_detector.toml" => SimDetectorConfig::from_toml_file(path)
            .map(drop)
            .map_err(|e| e.to_string()),
        _ => TrainConfig::from_toml_file(path)
            .map(drop)
            .map_err(|e| e.to_string()),
    };
    result.map_err(|e| format!("{}: {e}", path.display()))
}

#[test]
fn every_shipped_config_parses_and_validates() {
    let mut checked = 0;
    for dir in ["configs", "configs/experiments"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(repo(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        for f in &files {
            check(f).unwrap();
            checked += 1;
        }
    }
    // sim, map, rule, uniteam, detector, ten train configs (RL*: three, the last mile: four,
    // APRR's two stages, KuzHum) and twenty-five experiments.
    assert_eq!(checked, 40);
}

#[test]
fn the_rl_star_config_equals_the_defaults() {
    assert_eq!(train_config("configs/rl_star.toml"), TrainConfig::default());
}

#[test]
fn the_shipped_model_configs_resolve_to_what_its_runs_were_trained_with() {
    for (config, run) in [
        (
            "configs/rl_star_fields.toml",
            "models/runs/rl_star_fields/config.toml",
        ),
        (
            "configs/rl_star_fields_stophead.toml",
            "models/runs/rl_star_fields_stophead/config.toml",
        ),
        (
            "configs/last_mile.toml",
            "models/runs/last_mile/config.toml",
        ),
        (
            "configs/last_mile_stophead.toml",
            "models/runs/last_mile_stophead/config.toml",
        ),
        (
            "configs/last_mile_alpha30.toml",
            "models/runs/last_mile_alpha30/config.toml",
        ),
        (
            "configs/last_mile_alpha30_stophead.toml",
            "models/runs/last_mile_alpha30_stophead/config.toml",
        ),
        (
            "configs/aprr_stage1.toml",
            "models/runs/aprr_stage1/config.toml",
        ),
        (
            "configs/aprr_stage2.toml",
            "models/runs/aprr_stage2/config.toml",
        ),
    ] {
        assert_eq!(
            train_config(config),
            train_config(run),
            "{config} against {run}"
        );
    }
}

#[test]
fn an_overlay_changes_only_what_it_names() {
    let fields = train_config("configs/rl_star_fields.toml");
    let head = train_config("configs/rl_star_fields_stophead.toml");
    let mut expected = fields.clone();
    expected.total_env_steps = 200_000;
    expected.init_weights = "models/runs/rl_star_fields/model.safetensors".into();
    expected.optimizer.lr = 0.001;
    expected.optimizer.epochs = 4;
    expected.imitation.env_steps = 0;
    expected.stop_head.env_steps = 200_000;
    expected.net.stop_head = 64;
    assert_eq!(head, expected);
}

#[test]
fn bad_configs_name_the_file_and_the_field() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr_train_cfg");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("base.toml"), "seed = 3\n").unwrap();
    let cases = [
        ("[optimizer]\nminibatches = 3\n", "minibatches"),
        ("[net]\nhidden = 0\n", "net.hidden"),
        (
            "[task]\nperception = \"magic\"\n",
            "unknown variant `magic`",
        ),
        ("[task]\nperception = \"onnx\"\n", "task.perception"),
        ("[aprr]\nexplorer_lr = 2.0\n", "aprr.explorer_lr"),
        ("[task]\nheading_within_m = -1.0\n", "task.heading_within_m"),
        ("learning_rate = 1.0\n", "unknown field"),
        ("[ppo]\ngamma = 1.5\n", "gamma"),
        (
            "checkpoint_every = 5\nsnapshot_every = 12\n",
            "snapshot_every: 12 is not a multiple of checkpoint_every = 5",
        ),
        (
            "[imitation]\nexpert_share_end = 2.0\n",
            "imitation.expert_share_end",
        ),
        (
            "[imitation]\nvisible_weight = 0.0\n",
            "imitation.visible_weight",
        ),
        ("[imitation]\nvalue_coef = -1.0\n", "imitation.value_coef"),
        ("[stop_head]\nenv_steps = 10\n", "net.stop_head > 0"),
        (
            "[ppo]\nstop_by_head = true\n",
            "ppo.stop_by_head: is true, which needs a STOP head",
        ),
        (
            "[stop_head]\nenv_steps = 10\n[net]\nstop_head = 8\n",
            "set init_weights",
        ),
        (
            "[stop_head]\npositive_weight = 0.0\n",
            "stop_head.positive_weight",
        ),
        ("base = \"base.toml\"\nbc_env_steps = 5\n", "unknown field"),
        ("[ppo]\nentropy_coef = nan\n", "ppo.entropy_coef: is NaN"),
        (
            "[optimizer]\nadam_eps = -1.0\n",
            "optimizer.adam_eps: is -1, expected a finite number in (0, 1]",
        ),
        ("total_env_steps = 0\n", "total_env_steps: is 0"),
        (
            "[task]\nmax_steps = 0\n",
            "task.max_steps: is 0, expected 1..=100000",
        ),
        ("[net]\nmax_depth_m = inf\n", "net.max_depth_m is inf"),
        ("[optimizer]\nlr = nan\n", "optimizer.lr: is NaN"),
        ("base = \"missing.toml\"\n", "missing.toml"),
    ];
    for (i, (text, expected)) in cases.iter().enumerate() {
        let p = dir.join(format!("c{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let e = TrainConfig::from_toml_file(&p).unwrap_err().to_string();
        assert!(e.contains(expected), "{text}: {e}");
        assert!(e.contains(&dir.display().to_string()), "{e}");
    }
}

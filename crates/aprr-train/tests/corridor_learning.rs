//! The learning test: on a tiny corridor the PPO policy's success rises from chance to > 90%
//! within a fixed seeded budget; a run interrupted by a checkpoint and resumed gives the same
//! result as an uninterrupted one.

use aprr_train::{
    CorridorEnvs, ImitationConfig, TrainConfig, Trainer, UpdateMetrics, load_train_checkpoint,
    save_train_checkpoint,
};

mod common;
use common::{config, envs, run, serial};

#[test]
fn success_rises_from_chance_to_over_90_percent() {
    let _serial = serial();
    let mut t = Trainer::new(config(), envs()).unwrap();
    let first = t.update().unwrap();
    let mut last = first.clone();
    while !t.finished() && last.success_rate <= 0.95 {
        last = t.update().unwrap();
    }
    assert!(
        first.success_rate < 0.3,
        "chance is low: {}",
        first.success_rate
    );
    assert!(
        last.success_rate > 0.9,
        "after {} updates success is {}",
        last.update,
        last.success_rate
    );
}

#[test]
fn resume_gives_the_same_run() {
    let _serial = serial();
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr_resume");
    let mut a = Trainer::new(config(), envs()).unwrap();
    let straight = run(&mut a, 4);

    let mut b = Trainer::new(config(), envs()).unwrap();
    let mut resumed = run(&mut b, 2);
    save_train_checkpoint(&b, &dir).unwrap();
    drop(b);
    let mut c = Trainer::new(config(), envs()).unwrap();
    load_train_checkpoint(&mut c, &dir).unwrap();
    resumed.extend(run(&mut c, 2));

    let strip = |m: &UpdateMetrics| {
        let mut m = m.clone();
        for t in [
            &mut m.wall_s,
            &mut m.steps_per_s,
            &mut m.sim_s,
            &mut m.perception_s,
            &mut m.env_wall_s,
            &mut m.inference_s,
            &mut m.learning_s,
        ] {
            *t = 0.0;
        }
        m
    };
    let a: Vec<_> = straight.iter().map(strip).collect();
    let b: Vec<_> = resumed.iter().map(strip).collect();
    assert_eq!(a, b);
}

#[test]
fn resume_rejects_another_config_and_missing_checkpoints() {
    let _serial = serial();
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr_resume_bad");
    let mut t = Trainer::new(config(), envs()).unwrap();
    t.update().unwrap();
    save_train_checkpoint(&t, &dir).unwrap();
    let mut other = config();
    other.optimizer.lr = 5e-4;
    let mut u = Trainer::new(other, envs()).unwrap();
    let e = load_train_checkpoint(&mut u, &dir).unwrap_err().to_string();
    assert!(e.contains("another config"), "{e}");
    let e = load_train_checkpoint(&mut u, &dir.join("nope"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("trainer.json"), "{e}");
}

#[test]
fn behaviour_cloning_learns_the_expert_then_hands_over_to_ppo() {
    let _serial = serial();
    let config = TrainConfig {
        imitation: ImitationConfig {
            env_steps: 8 * 32 * 40,
            ..ImitationConfig::default()
        },
        total_env_steps: 8 * 32 * 41,
        ..config()
    };
    let mut t = Trainer::new(config, envs()).unwrap();
    let ms = run(&mut t, 41);
    assert!(ms[..40].iter().all(|m| m.phase == "bc"));
    assert_eq!(ms[40].phase, "ppo");
    assert!(ms[0].bc_accuracy < 0.9, "{}", ms[0].bc_accuracy);
    let acc: Vec<f32> = ms.iter().map(|m| m.bc_accuracy).collect();
    assert!(ms[39].bc_accuracy > 0.95, "{acc:?}");
    // The expert always succeeds, and the cloned policy nearly so when it acts.
    assert!(ms[39].success_rate == 1.0);
    assert!(ms[40].success_rate > 0.9, "{}", ms[40].success_rate);
}

#[test]
fn dagger_learns_on_the_policys_own_states_then_hands_over_to_ppo() {
    let _serial = serial();
    let config = TrainConfig {
        imitation: ImitationConfig {
            env_steps: 8 * 32 * 40,
            expert_share_end: 0.0,
            ..ImitationConfig::default()
        },
        total_env_steps: 8 * 32 * 41,
        ..config()
    };
    let mut t = Trainer::new(config, envs()).unwrap();
    let ms = run(&mut t, 41);
    assert!(ms[..40].iter().all(|m| m.phase == "bc"));
    // The first update is the expert's alone; later the policy's own samples drive too, and
    // its early mistakes (a STOP before the end) show in the success rate.
    assert_eq!(ms[0].success_rate, 1.0);
    let success: Vec<f32> = ms.iter().map(|m| m.success_rate).collect();
    assert!(ms[..40].iter().any(|m| m.success_rate < 1.0), "{success:?}");
    // By the end the policy drives almost alone, and still succeeds.
    assert!(ms[39].bc_accuracy > 0.95, "{}", ms[39].bc_accuracy);
    assert!(ms[40].success_rate > 0.9, "{success:?}");
}

#[test]
fn init_weights_start_a_run_from_saved_weights_and_a_missing_file_is_named() {
    let _serial = serial();
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr_init_weights");
    let mut t = Trainer::new(config(), envs()).unwrap();
    run(&mut t, 3);
    save_train_checkpoint(&t, &dir).unwrap();
    let weights = dir.join("model.safetensors");
    let started = TrainConfig {
        seed: 99,
        init_weights: weights.display().to_string(),
        ..config()
    };
    let u = Trainer::new(started, envs()).unwrap();
    let params = |t: &Trainer<CorridorEnvs>| aprr_policy::Policy::new(t.model(), config().net);
    // Same weights: the same outputs on the same observations.
    let obs = aprr_policy::ObsBatch::zeros(&config().net, 2);
    let step = |p: aprr_policy::Policy| {
        let mut s = p.initial_state(2);
        p.step(&obs, &mut s, &[0.0, 0.0]).unwrap().probs
    };
    assert_eq!(step(params(&t)), step(params(&u)));
    assert_eq!(u.updates(), 0);
    let missing = TrainConfig {
        init_weights: dir.join("nope.safetensors").display().to_string(),
        ..config()
    };
    let e = Trainer::new(missing, envs()).err().unwrap().to_string();
    assert!(e.contains("nope.safetensors"), "{e}");
}

#[test]
fn cloning_with_the_critic_on_trains_the_critic_without_hurting_the_imitation() {
    let _serial = serial();
    let config = TrainConfig {
        imitation: ImitationConfig {
            env_steps: 8 * 32 * 40,
            value_coef: 0.5,
            ..ImitationConfig::default()
        },
        total_env_steps: 8 * 32 * 40,
        ..config()
    };
    let mut t = Trainer::new(config, envs()).unwrap();
    let ms = run(&mut t, 40);
    // The imitation is as good as without the critic (the value loss reaches only its head).
    let acc: Vec<f32> = ms.iter().map(|m| m.bc_accuracy).collect();
    assert!(ms[39].bc_accuracy > 0.95, "{acc:?}");
    // The critic moves toward the returns (about +10 a success): its loss falls several-fold.
    let value: Vec<f32> = ms.iter().map(|m| m.value_loss).collect();
    assert!(
        ms[0].value_loss > 20.0 && ms[39].value_loss < ms[0].value_loss / 4.0,
        "{value:?}"
    );
}

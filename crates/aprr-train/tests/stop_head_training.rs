//! STOP-head training: a run that adds a STOP head to a trained network and trains it alone
//! changes the head and nothing else, and the head survives a checkpoint round trip.

use aprr_policy::{
    ActorCritic, CheckpointMeta, NetConfig, ObsBatch, Policy, burn::prelude::Device,
    load_checkpoint, save_checkpoint,
};
use aprr_train::{ObjectNavEnvs, OptimizerConfig, StopHeadTrainingConfig, TrainConfig, Trainer};

fn net() -> NetConfig {
    NetConfig {
        image_features: 16,
        pose_features: 8,
        goal_embedding: 2,
        action_embedding: 4,
        hidden: 16,
        ..NetConfig::default()
    }
}

/// A policy with a head, and without, on the same probe observations: (action probabilities,
/// values, STOP-head probabilities).
fn outputs(model: &ActorCritic, net: &NetConfig) -> (Vec<f32>, Vec<f32>, Vec<f32>) {
    let policy = Policy::new(model, net.clone());
    let mut obs = ObsBatch::zeros(net, 2);
    obs.image.iter_mut().enumerate().for_each(|(i, v)| {
        *v = (i % 7) as f32 / 7.0;
    });
    let mut state = policy.initial_state(2);
    let step = policy.step(&obs, &mut state, &[0.0, 0.0]).unwrap();
    (step.probs, step.values, step.stop)
}

#[test]
fn stop_head_training_changes_the_head_alone() {
    let dir_scratch = tempfile::tempdir().unwrap();
    let dir = dir_scratch.path().join("aprr_stop_head");
    std::fs::create_dir_all(&dir).unwrap();
    let trained = dir.join("policy.safetensors");
    let base = ActorCritic::seeded(&net(), &Device::flex(), 3);
    let meta = |net: NetConfig| CheckpointMeta {
        net,
        env_steps: 0,
        updates: 0,
        note: "test".into(),
    };
    save_checkpoint(&trained, &base, &meta(net())).unwrap();

    let with_head = NetConfig {
        stop_head: 8,
        ..net()
    };
    let config = TrainConfig {
        num_envs: 2,
        rollout_steps: 16,
        total_env_steps: 64,
        optimizer: OptimizerConfig {
            minibatches: 1,
            lr: 1e-2,
            ..OptimizerConfig::default()
        },
        stop_head: StopHeadTrainingConfig {
            env_steps: 64,
            ..StopHeadTrainingConfig::default()
        },
        init_weights: trained.display().to_string(),
        net: with_head.clone(),
        ..TrainConfig::default()
    };
    let mut trainer = Trainer::new(config.clone(), ObjectNavEnvs::new(&config).unwrap()).unwrap();
    let (probs0, values0, stop0) = outputs(trainer.model(), &with_head);
    assert_eq!(
        (probs0.clone(), values0.clone()),
        {
            let (p, v, s) = outputs(&base, &net());
            assert!(s.is_empty(), "no head, no STOP probabilities");
            (p, v)
        },
        "the trunk, actor and critic are the trained policy's"
    );
    assert_eq!(stop0.len(), 2);
    let m = trainer.update().unwrap();
    assert_eq!(m.phase, "stop-head");
    assert!(m.stop_loss > 0.0 && (0.0..=1.0).contains(&m.stop_positives));
    let (probs1, values1, stop1) = outputs(trainer.model(), &with_head);
    assert_eq!((probs1, values1), (probs0, values0), "only the head learns");
    assert_ne!(stop1, stop0, "the head learns");

    let saved = dir.join("with_head.safetensors");
    save_checkpoint(&saved, trainer.model(), &meta(with_head.clone())).unwrap();
    let (loaded, loaded_meta) = load_checkpoint(&saved, &Device::flex()).unwrap();
    assert_eq!(loaded_meta.net, with_head);
    assert_eq!(
        outputs(&loaded, &with_head),
        outputs(trainer.model(), &with_head)
    );
}

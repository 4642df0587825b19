//! The last-mile training task: its starts, its teacher, its episode ends and its resumability.

use aprr_perception::PerceptionMode;
use aprr_policy::{NetConfig, ObsBatch};
use aprr_sim::{SimConfig, cup_room};
use aprr_train::{
    ImitationConfig, LabelSource, LastMileEnvs, LastMileTaskConfig, OptimizerConfig, StepInfo,
    TaskConfig, TaskKind, TrainConfig, VecEnv,
};
use aprr_types::Action;

fn config(stop_start_share: f32) -> TrainConfig {
    TrainConfig {
        num_envs: 2,
        optimizer: OptimizerConfig {
            minibatches: 1,
            ..Default::default()
        },
        imitation: ImitationConfig {
            env_steps: 1,
            ..Default::default()
        },
        net: NetConfig {
            map_size: 16,
            map_factor: 4,
            map_egocentric: true,
            egomotion: true,
            detection_inputs: true,
            ..NetConfig::default()
        },
        task: TaskConfig {
            kind: TaskKind::LastMile,
            perception: PerceptionMode::Gt,
            ..TaskConfig::default()
        },
        last_mile: LastMileTaskConfig {
            stop_episodes: 6,
            stop_start_share,
            ..LastMileTaskConfig::default()
        },
        ..TrainConfig::default()
    }
}

/// Steps `envs` with the teacher's actions `n` times; the infos of every step.
fn drive(envs: &mut LastMileEnvs, c: &TrainConfig, n: usize) -> Vec<StepInfo> {
    let mut obs = ObsBatch::zeros(&c.net, c.num_envs);
    let mut actions = vec![Action::Stop; c.num_envs];
    let mut infos = vec![StepInfo::default(); c.num_envs];
    let mut all = Vec::new();
    for _ in 0..n {
        envs.observe(&c.net, &mut obs).unwrap();
        assert!(envs.expert_actions(&mut actions));
        envs.step(&actions, &mut infos).unwrap();
        all.extend_from_slice(&infos);
    }
    all
}

/// The teacher reaches a rewarded STOP (within 0.1 m of a viewpoint, facing it) from most
/// starts of both kinds, and every episode ends within the budget.
#[test]
fn the_teacher_finishes_most_last_miles_within_the_budget() {
    let c = config(0.5);
    let mut envs = LastMileEnvs::new(&c).unwrap();
    assert!(
        !envs.stop_starts().is_empty(),
        "Rule* stopped on some of 6 episodes"
    );
    let ended: Vec<_> = drive(&mut envs, &c, 400)
        .into_iter()
        .filter_map(|i| i.episode)
        .collect();
    assert!(ended.len() >= 10, "{} episodes", ended.len());
    let successes = ended.iter().filter(|e| e.success).count();
    assert!(
        successes * 10 >= ended.len() * 7,
        "{successes} of {} successes",
        ended.len()
    );
    assert!(ended.iter().all(|e| e.steps <= c.last_mile.budget_steps));
    // A success earns the STOP reward: the return is above it less the steps' slack.
    for e in ended.iter().filter(|e| e.success) {
        assert!(e.episode_return > 5.0, "{e:?}");
    }
}

/// The same config gives the same starts and rewards; a snapshot restored into fresh
/// environments continues exactly as the original.
#[test]
fn snapshots_restore_the_episodes_exactly() {
    let c = config(0.5);
    let mut a = LastMileEnvs::new(&c).unwrap();
    drive(&mut a, &c, 37);
    let snapshot = a.snapshot();
    let mut b = LastMileEnvs::new(&c).unwrap();
    b.restore(&snapshot).unwrap();
    assert_eq!(b.snapshot(), snapshot);
    let (ra, rb) = (drive(&mut a, &c, 60), drive(&mut b, &c, 60));
    assert_eq!(ra, rb);
    let mut fresh = LastMileEnvs::new(&c).unwrap();
    let mut again = LastMileEnvs::new(&c).unwrap();
    assert_eq!(drive(&mut fresh, &c, 50), drive(&mut again, &c, 50));
}

/// A STOP at the first step of a random start (0.5-3 m from the candidate) is penalised.
#[test]
fn an_early_stop_away_from_the_viewpoints_costs_the_penalty() {
    let c = config(0.0);
    let mut envs = LastMileEnvs::new(&c).unwrap();
    let mut obs = ObsBatch::zeros(&c.net, 2);
    envs.observe(&c.net, &mut obs).unwrap();
    let mut infos = vec![StepInfo::default(); 2];
    envs.step(&[Action::Stop, Action::Stop], &mut infos)
        .unwrap();
    for i in &infos {
        assert!(i.done);
        let e = i.episode.unwrap();
        if !e.success {
            assert!(i.reward < -4.9, "{i:?}");
        }
        assert_eq!(e.steps, 1);
    }
}

/// On fixed episodes of a hand-built room (random starts 1-2 m from the cup), the teacher
/// finishes most last miles (measured: 79 of 101 in 60 steps; the misses run out of steps where
/// the table is in the way).
#[test]
fn on_a_hand_built_room_the_teacher_finishes_most_last_miles() {
    let mut c = config(0.0);
    c.num_envs = 4;
    c.last_mile.random_min_m = 1.0;
    c.last_mile.random_max_m = 2.0;
    c.last_mile.budget_steps = 60;
    c.last_mile.stop_episodes = 0;
    let (library, episode) = cup_room(&SimConfig::default()).unwrap();
    let mut envs = LastMileEnvs::on_episodes(&c, library.clone(), vec![episode]).unwrap();
    let ended: Vec<_> = drive(&mut envs, &c, 600)
        .into_iter()
        .filter_map(|i| i.episode)
        .collect();
    let ok = ended.iter().filter(|e| e.success).count();
    assert!(
        ended.len() > 100 && ok * 10 >= ended.len() * 7,
        "{ok} of {}",
        ended.len()
    );
    assert!(LastMileEnvs::on_episodes(&c, library, Vec::new()).is_err());
}

/// With `budget_ends_with_stop`, a last mile that only turns ends at its budget with Eq. 9's
/// STOP term (+10 or -5 on the last step, success as the place decides); without it the last
/// step carries the slack only and no episode succeeds.
#[test]
fn a_spent_budget_ends_with_the_stop_reward_when_asked() {
    for ends_with_stop in [false, true] {
        let mut c = config(0.0);
        c.last_mile.budget_steps = 5;
        c.last_mile.stop_episodes = 0;
        c.last_mile.budget_ends_with_stop = ends_with_stop;
        let (library, episode) = cup_room(&SimConfig::default()).unwrap();
        let mut envs = LastMileEnvs::on_episodes(&c, library, vec![episode]).unwrap();
        let mut obs = ObsBatch::zeros(&c.net, c.num_envs);
        let mut infos = vec![StepInfo::default(); c.num_envs];
        let turns = vec![Action::TurnLeft; c.num_envs];
        let mut ends = Vec::new();
        for _ in 0..25 {
            envs.observe(&c.net, &mut obs).unwrap();
            envs.step(&turns, &mut infos).unwrap();
            ends.extend(infos.iter().filter(|i| i.episode.is_some()).cloned());
        }
        assert!(ends.len() >= 8 && ends.iter().all(|i| i.episode.unwrap().steps == 5));
        for i in &ends {
            let e = i.episode.unwrap();
            if ends_with_stop {
                let term = if e.success { 10.0 } else { -5.0 };
                assert!((i.reward - term).abs() < 1.0, "{i:?}");
            } else {
                assert!(!e.success && i.reward.abs() < 1.0, "{i:?}");
            }
        }
    }
}

/// Near-miss starts (a gathered STOP's episode, moved to within 0.6 m geodesic of a viewpoint)
/// are a few teacher steps from success: shorter last miles than random starts 0.5-3 m from a
/// candidate (measured: 5.5 steps against 8.4), and most of them end in a rewarded STOP.
#[test]
fn near_miss_starts_are_a_few_steps_from_success() {
    let steps = |near_share: f32| {
        let mut c = config(0.0);
        c.last_mile.near_start_share = near_share;
        let mut envs = LastMileEnvs::new(&c).unwrap();
        let ended: Vec<_> = drive(&mut envs, &c, 300)
            .into_iter()
            .filter_map(|i| i.episode)
            .collect();
        let ok = ended.iter().filter(|e| e.success).count();
        let mean = ended.iter().map(|e| e.steps as f32).sum::<f32>() / ended.len() as f32;
        (ok, ended.len(), mean)
    };
    let (ok, n, near) = steps(1.0);
    let (_, _, random) = steps(0.0);
    assert!(
        n >= 20 && ok * 10 >= n * 8,
        "{ok} of {n} near-miss starts succeed"
    );
    assert!(
        near < 0.8 * random,
        "mean steps: near {near}, random {random}"
    );
}

/// A near-miss share above what the STOP starts leave is refused, naming the field.
#[test]
fn a_near_share_beyond_the_rest_is_refused() {
    let mut c = config(0.6);
    c.last_mile.near_start_share = 0.5;
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("last_mile.near_start_share"), "{e}");
}

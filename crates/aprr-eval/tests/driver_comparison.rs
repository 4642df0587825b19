//! The driver comparison (`aprr compare-drivers`): its base is Rule*'s own episode, step for
//! step; its branches leave the base where they say, and the results do not depend on the
//! thread count; bad parameters are refused by name.

use aprr_agent::{RuleAgent, RuleConfig};
use aprr_eval::{
    BranchPoint, ComparisonConfig, EvalError, PerceptionConfig, StretchDriver, compare_drivers,
    run_episode,
};
use aprr_perception::PerceptionMode;
use aprr_policy::{ActionSelection, AprrAgent, LambdaMode};
use aprr_sim::{Env, Episode, HomeLibrary, SimConfig, train_episode};
use aprr_sim_perception::make_perception;
use std::path::PathBuf;
use std::sync::Arc;

fn shipped() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/aprr_explore.safetensors")
}

fn config(threads: usize) -> ComparisonConfig {
    ComparisonConfig {
        every: 100,
        hold: 8,
        selection: ActionSelection::Sample,
        driver: StretchDriver::CategoryNet,
        perception: PerceptionConfig::of_mode(PerceptionMode::Gt),
        threads,
    }
}

fn run(
    config: &ComparisonConfig,
    library: &Arc<HomeLibrary>,
    episodes: &[Episode],
) -> Result<Vec<BranchPoint>, EvalError> {
    let make = || {
        AprrAgent::from_checkpoint(
            &shipped(),
            RuleConfig::default(),
            LambdaMode::Fixed(0.0),
            ActionSelection::Greedy,
        )
        .map_err(EvalError::from)
    };
    compare_drivers(config, library.clone(), episodes, &make)
}

#[test]
fn the_base_is_rule_stars_episode_and_branches_leave_it_where_they_say() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let episodes: Vec<Episode> = (0..2)
        .map(|k| train_episode(&library, 0, k).unwrap())
        .collect();
    let points = run(&config(2), &library, &episodes).unwrap();
    assert_eq!(points, run(&config(1), &library, &episodes).unwrap());
    let mut env = Env::new(library.clone());
    let perception = PerceptionConfig::of_mode(PerceptionMode::Gt);
    for e in &episodes {
        let mut detector = make_perception(&perception).unwrap();
        let mut rule = RuleAgent::new(RuleConfig::default()).unwrap();
        let (r, _) = run_episode(&mut env, detector.as_mut(), &mut rule, e, 0).unwrap();
        let mine: Vec<&BranchPoint> = points.iter().filter(|p| p.episode == e.id.0).collect();
        // A branch at every 100th step the base acted on (none at the last).
        assert_eq!(mine.len() as u32, (r.steps - 1) / 100, "episode {}", e.id.0);
        for (k, p) in mine.iter().enumerate() {
            assert_eq!(p.step, 100 * (k as u32 + 1));
            assert_eq!(p.base.success, r.metrics.success);
            assert_eq!(p.base.steps, r.steps);
            assert!(p.branch.steps > p.step, "a branch takes its own steps");
            assert!(p.lambda.is_some_and(|l| (0.0..=1.0).contains(&l)));
            assert!(!p.input.is_empty());
        }
    }
    assert!(!points.is_empty());
    // The control's stretches leave the same base at the same points.
    let control = ComparisonConfig {
        driver: StretchDriver::RandomMoves,
        ..config(2)
    };
    let random = run(&control, &library, &episodes[..1]).unwrap();
    let first: Vec<&BranchPoint> = points
        .iter()
        .filter(|p| p.episode == episodes[0].id.0)
        .collect();
    assert_eq!(random.len(), first.len());
    for (r, p) in random.iter().zip(first) {
        assert_eq!((r.episode, r.step, r.base), (p.episode, p.step, p.base));
        assert!(r.branch.steps > r.step);
    }
}

#[test]
fn bad_parameters_are_refused_by_name() {
    let library = Arc::new(HomeLibrary::new(SimConfig::default()));
    let episodes = [train_episode(&library, 0, 0).unwrap()];
    for (every, hold, field) in [(0, 8, "every = 0"), (50, 801, "hold = 801")] {
        let c = ComparisonConfig {
            every,
            hold,
            ..config(1)
        };
        let e = run(&c, &library, &episodes).unwrap_err().to_string();
        assert!(e.contains(field) && e.contains("1..=800"), "{e}");
    }
    let c = ComparisonConfig {
        selection: ActionSelection::NeverStop,
        ..config(1)
    };
    let e = run(&c, &library, &episodes).unwrap_err().to_string();
    assert!(e.contains("`greedy` or `sample`"), "{e}");
}

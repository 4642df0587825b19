//! APRR's two drivers compared from the same state (ours; issue 18's counterfactual): an episode
//! is driven by the Rule Model alone (lambda fixed at 0 and its argmax: Rule* exactly, the base),
//! and at every `every`-th step a copy of it (simulator, detector, loop state and agent) is
//! driven by the Category Net for `hold` steps (or, the control, by random moves), then by the
//! Rule Model again to its end. Both ends are scored as the evaluator scores an episode, so each
//! branch point says whether giving the wheel to the Category Net for a stretch there turns the
//! episode's outcome, with the episode's luck taken out: with ground truth the base and the rest
//! of a branch are deterministic, and the stretch's draws come from a stream of the episode and
//! step alone.

use crate::episode_progress::EpisodeProgress;
use crate::error::{EvalError, EvalResult};
use aprr_agent::Agent;
use aprr_policy::{ActionSelection, AprrAgent, LambdaMode, choose};
use aprr_sim::{Env, Episode, HomeLibrary, Privileged};
use aprr_sim_perception::{PerceptionConfig, SimPerception, make_perception};
use aprr_types::Action;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// What to compare.
#[derive(Clone, Debug)]
pub struct ComparisonConfig {
    /// Branch at every `every`-th step of the base episode (1..=800).
    pub every: u32,
    /// Steps the Category Net drives a branch before the Rule Model takes over again (1..=800).
    pub hold: u32,
    /// How the Category Net chooses in its stretch (`greedy` or `sample`).
    pub selection: ActionSelection,
    /// Who drives the stretch.
    pub driver: StretchDriver,
    /// Perception of both drivers.
    pub perception: PerceptionConfig,
    /// Worker threads (the results do not depend on them).
    pub threads: usize,
}

/// Who drives a branch's stretch.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StretchDriver {
    /// The Category Net (APRR's A_rl).
    CategoryNet,
    /// Moves drawn uniformly (forward, left, right; never STOP): the control that tells a
    /// stretch's skill from its being a perturbation of the rules.
    RandomMoves,
}

impl std::str::FromStr for StretchDriver {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "category-net" => Ok(Self::CategoryNet),
            "random-moves" => Ok(Self::RandomMoves),
            _ => Err(format!(
                "unknown stretch driver `{s}`, expected `category-net` or `random-moves`"
            )),
        }
    }
}

/// How one run of an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The evaluator's success.
    pub success: bool,
    /// Steps taken in all.
    pub steps: u32,
    /// It ran into the step limit.
    pub step_limit: bool,
}

/// One branch point: where it was and how both runs from it ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// Episode id.
    pub episode: u32,
    /// Steps taken before the branch (the branch's first action is its step `step + 1`).
    pub step: u32,
    /// F: the Rule Model's visit count of the agent's cell.
    pub visits: u16,
    /// The checkpoint's Decision Net's lambda here (`None` without one).
    pub lambda: Option<f32>,
    /// The Rule Model's choice here differs from the Category Net's most probable action.
    pub disagree: bool,
    /// The Decision Net's input here (empty without a Decision Net).
    pub input: Vec<f32>,
    /// The Rule Model drove on.
    pub base: Outcome,
    /// The stretch's driver drove first, then the Rule Model.
    pub branch: Outcome,
}

impl BranchPoint {
    /// +1 when the stretch turned a failure into a success, -1 the other way, 0 otherwise.
    pub fn turned(&self) -> i8 {
        self.branch.success as i8 - self.base.success as i8
    }
}

/// The branch points of `episodes` under `config`, in episode order, for the agent `make`
/// builds (one per worker; its lambda and choice are set here).
pub fn compare_drivers(
    config: &ComparisonConfig,
    library: Arc<HomeLibrary>,
    episodes: &[Episode],
    make: &(dyn Fn() -> EvalResult<AprrAgent> + Sync),
) -> EvalResult<Vec<BranchPoint>> {
    validate(config)?;
    let progress = Progress::new(episodes.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(config.threads.max(1))
        .build()
        .map_err(|e| EvalError::Invalid(e.to_string()))?;
    let per_episode: Vec<EvalResult<Vec<BranchPoint>>> = pool.install(|| {
        episodes
            .par_iter()
            .map_init(
                || -> EvalResult<_> {
                    let detector = make_perception(&config.perception)?;
                    let mut env = Env::new(library.clone());
                    env.set_rgb(detector.reads_rgb());
                    Ok((env, detector, make()?))
                },
                |parts, episode| {
                    let (env, detector, agent) = parts
                        .as_mut()
                        .map_err(|e| EvalError::Invalid(e.to_string()))?;
                    let points = compare_episode(config, env, detector.as_mut(), agent, episode);
                    progress.tick(points.as_ref().map_or(0, Vec::len));
                    points
                },
            )
            .collect()
    });
    let mut out = Vec::new();
    for points in per_episode {
        out.extend(points?);
    }
    Ok(out)
}

/// Plain progress lines on stderr, at every 5% of the episodes.
struct Progress {
    total: usize,
    done: AtomicUsize,
    points: AtomicUsize,
    started: Instant,
}

impl Progress {
    fn new(total: usize) -> Self {
        Self {
            total,
            done: AtomicUsize::new(0),
            points: AtomicUsize::new(0),
            started: Instant::now(),
        }
    }

    /// One more episode done, with `points` branch points.
    fn tick(&self, points: usize) {
        let points = self.points.fetch_add(points, Ordering::Relaxed) + points;
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if done.is_multiple_of((self.total / 20).max(1)) || done == self.total {
            eprintln!(
                "driver comparison: {done}/{} episodes, {points} branch points, {:.0} s",
                self.total,
                self.started.elapsed().as_secs_f64()
            );
        }
    }
}

fn validate(config: &ComparisonConfig) -> EvalResult<()> {
    for (field, v) in [("every", config.every), ("hold", config.hold)] {
        if !(1..=800).contains(&v) {
            return Err(EvalError::Invalid(format!(
                "driver comparison: {field} = {v}, expected 1..=800"
            )));
        }
    }
    if !matches!(
        config.selection,
        ActionSelection::Greedy | ActionSelection::Sample
    ) {
        return Err(EvalError::Invalid(format!(
            "driver comparison: the Category Net chooses by `greedy` or `sample`, not {:?}",
            config.selection
        )));
    }
    Ok(())
}

/// The random-moves control's actions.
const MOVES: [Action; 3] = [Action::MoveForward, Action::TurnLeft, Action::TurnRight];

/// The seed of a branch's stretch: a function of the episode and the step alone.
fn branch_seed(episode: &Episode, step: u32) -> u64 {
    0xb4a2_0000_0000_0000 ^ ((episode.id.0 as u64) << 16) ^ step as u64
}

/// Where a branch left the base, before its outcome is known.
struct Pending {
    step: u32,
    visits: u16,
    lambda: Option<f32>,
    disagree: bool,
    input: Vec<f32>,
    branch: Outcome,
}

/// One episode's base run and its branches.
fn compare_episode(
    config: &ComparisonConfig,
    env: &mut Env,
    detector: &mut dyn SimPerception,
    agent: &mut AprrAgent,
    episode: &Episode,
) -> EvalResult<Vec<BranchPoint>> {
    agent.set_choice(LambdaMode::Fixed(0.0), ActionSelection::Greedy, 0)?;
    agent.keep_decision_inputs(true);
    let mut p = EpisodeProgress::start(env, detector, agent, &mut [], episode)?;
    let mut pending = Vec::new();
    let base = loop {
        let branch = (p.step > 0 && p.step.is_multiple_of(config.every))
            .then(|| {
                let fork = detector.fork().ok_or_else(|| {
                    EvalError::Invalid("this detector cannot be copied to branch".into())
                })?;
                let seed = branch_seed(episode, p.step);
                run_branch(config, p.clone(), env.clone(), fork, agent.clone(), seed)
            })
            .transpose()?;
        p.perceive(env, detector)?;
        let action = agent.act(&p.percept(env));
        p.check(agent)?;
        if let Some(branch) = branch {
            pending.push(branch_point(&p, agent, action, branch));
        }
        if let Some(last) = p.execute(env, action, 0)? {
            break outcome(p, env, agent, last);
        }
    };
    Ok(pending
        .into_iter()
        .map(|b| BranchPoint {
            episode: episode.id.0,
            step: b.step,
            visits: b.visits,
            lambda: b.lambda,
            disagree: b.disagree,
            input: b.input,
            base,
            branch: b.branch,
        })
        .collect())
}

/// What the base saw at the branch point (the agent has just chosen `ruled` there, the Rule
/// Model's choice).
fn branch_point(p: &EpisodeProgress, agent: &AprrAgent, ruled: Action, branch: Outcome) -> Pending {
    let visits = agent
        .semantic_map()
        .map_or(0, |m| m.visits()[m.agent_cell()]);
    let input = agent.decision_input().to_vec();
    // The Category Net's most probable action (the argmax draws nothing).
    let a_rl = agent.distributions().0;
    let rl = choose(
        a_rl,
        ActionSelection::Greedy,
        &mut ChaCha8Rng::seed_from_u64(0),
    );
    let lambda = (!input.is_empty())
        .then(|| agent.decision_lambda(&input))
        .flatten();
    Pending {
        step: p.step - 1,
        visits,
        lambda,
        disagree: rl != ruled,
        input,
        branch,
    }
}

/// A copy of the episode driven by the stretch's driver for `config.hold` steps, then by the
/// Rule Model to its end.
fn run_branch(
    config: &ComparisonConfig,
    mut p: EpisodeProgress,
    mut env: Env,
    mut detector: Box<dyn SimPerception>,
    mut agent: AprrAgent,
    seed: u64,
) -> EvalResult<Outcome> {
    agent.keep_decision_inputs(false);
    agent.set_choice(LambdaMode::Fixed(1.0), config.selection, seed)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5a5a);
    let mut driven = 0;
    loop {
        if driven == config.hold {
            agent.rules_only();
        }
        p.perceive(&env, detector.as_mut())?;
        let mut action = agent.act(&p.percept(&env));
        p.check(&mut agent)?;
        if driven < config.hold && config.driver == StretchDriver::RandomMoves {
            action = MOVES[rng.random_range(0..MOVES.len())];
            agent.executed(action);
        }
        if let Some(last) = p.execute(&mut env, action, 0)? {
            return Ok(outcome(p, &env, &agent, last));
        }
        driven += 1;
    }
}

/// The evaluator's record of the run that ended with `last`, in short.
fn outcome(p: EpisodeProgress, env: &Env, agent: &AprrAgent, last: Privileged) -> Outcome {
    let (r, _) = p.finish(env, agent, None, last);
    Outcome {
        success: r.metrics.success,
        steps: r.steps,
        step_limit: r.end_reason == "max_steps",
    }
}

/// The branch points of one group and what their stretches turned.
#[derive(Clone, Debug, PartialEq)]
pub struct BranchGroup {
    /// The group's name ("all", "F 2-4", "step 100-199", ...).
    pub name: String,
    /// Points in it.
    pub n: usize,
    /// Stretches that turned a failure into a success.
    pub won: usize,
    /// Stretches that turned a success into a failure.
    pub lost: usize,
    /// The checkpoint's mean lambda at the won, lost and unchanged points (`None`: no such point,
    /// or no Decision Net).
    pub lambda: [Option<f32>; 3],
}

impl BranchGroup {
    fn of(name: String, points: &[&BranchPoint]) -> Self {
        let count = |sign: i8| points.iter().filter(|b| b.turned() == sign).count();
        let lambda = |sign: i8| {
            let l: Vec<f32> = points
                .iter()
                .filter(|b| b.turned() == sign)
                .filter_map(|b| b.lambda)
                .collect();
            (!l.is_empty()).then(|| l.iter().sum::<f32>() / l.len() as f32)
        };
        Self {
            name,
            n: points.len(),
            won: count(1),
            lost: count(-1),
            lambda: [lambda(1), lambda(-1), lambda(0)],
        }
    }

    /// Net wins per point.
    pub fn net(&self) -> f64 {
        (self.won as f64 - self.lost as f64) / self.n.max(1) as f64
    }
}

/// The groups of `points` a summary shows: all of them, by F (the Rule Model's visit count of
/// the agent's cell), by the episode's progress, by whether the Category Net's most probable
/// action differed from the Rule Model's, and by the base's outcome.
pub fn branch_groups(points: &[BranchPoint]) -> Vec<BranchGroup> {
    let group = |name: String, f: &dyn Fn(&BranchPoint) -> bool| {
        let members: Vec<&BranchPoint> = points.iter().filter(|b| f(b)).collect();
        BranchGroup::of(name, &members)
    };
    let mut out = vec![group("all".into(), &|_| true)];
    for (lo, hi) in [(0, 1), (2, 4), (5, 15), (16, u16::MAX)] {
        let name = match hi {
            u16::MAX => format!("F >= {lo}"),
            _ => format!("F {lo}-{hi}"),
        };
        out.push(group(name, &|b| (lo..=hi).contains(&b.visits)));
    }
    for (lo, hi) in [(0, 99), (100, 199), (200, 399), (400, 799)] {
        out.push(group(format!("step {lo}-{hi}"), &|b| {
            (lo..=hi).contains(&b.step)
        }));
    }
    out.push(group("drivers disagree".into(), &|b| b.disagree));
    out.push(group("drivers agree".into(), &|b| !b.disagree));
    out.push(group("base failed".into(), &|b| !b.base.success));
    out.push(group("base succeeded".into(), &|b| b.base.success));
    out
}

/// A markdown table of [`branch_groups`]: per group the points, how many stretches won and
/// lost, the net per point, and the checkpoint's mean lambda at each kind of point.
pub fn summary_table(points: &[BranchPoint]) -> String {
    let mut t = String::from(
        "| branch points | n | won | lost | net per point | lambda (won) | lambda (lost) | \
         lambda (same) |\n|---|---|---|---|---|---|---|---|\n",
    );
    let show = |l: Option<f32>| l.map_or("-".to_string(), |l| format!("{l:.3}"));
    for g in branch_groups(points) {
        t += &format!(
            "| {} | {} | {} | {} | {:+.3} | {} | {} | {} |\n",
            g.name,
            g.n,
            g.won,
            g.lost,
            g.net(),
            show(g.lambda[0]),
            show(g.lambda[1]),
            show(g.lambda[2])
        );
    }
    t
}

/// Writes `points` to `path`, one JSON object per line (`branch_points.jsonl`).
pub fn write_branch_points(path: &std::path::Path, points: &[BranchPoint]) -> EvalResult<()> {
    use std::io::Write;
    let io = crate::error::io_error(path);
    let mut f = std::io::BufWriter::new(std::fs::File::create(path).map_err(&io)?);
    for p in points {
        let line = serde_json::to_string(p).map_err(|e| EvalError::Invalid(e.to_string()))?;
        writeln!(f, "{line}").map_err(&io)?;
    }
    f.flush().map_err(&io)
}

/// The branch points of a file [`write_branch_points`] wrote.
pub fn read_branch_points(path: &std::path::Path) -> EvalResult<Vec<BranchPoint>> {
    let text = std::fs::read_to_string(path).map_err(crate::error::io_error(path))?;
    text.lines()
        .enumerate()
        .map(|(k, line)| {
            serde_json::from_str(line).map_err(|e| EvalError::Io {
                path: path.display().to_string(),
                message: format!("line {} is not a branch point: {e}", k + 1),
            })
        })
        .collect()
}

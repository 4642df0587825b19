//! N last-mile training environments (paper Sec. 3.5; TASK.md section 7), stepped in parallel:
//! short episodes that start where a last mile starts, (a) at a pose where Rule* called STOP on
//! a `train` episode, with Rule*'s map, or (b) at a random pose 0.5-3 m from a candidate with the
//! target in view and a fresh map, or (c) near a miss (a pose a turn or a few steps from a
//! viewpoint, on a gathered STOP's episode with its map), mixed by `last_mile.stop_start_share`
//! and `last_mile.near_start_share`; each ends at the policy's STOP or after
//! `last_mile.budget_steps`. The reward is Eq. 7-9 (`last_mile_reward.rs`). Ground truth reaches
//! only the reward, the starts and the teacher.

use crate::env_snapshot::{read_snapshot, write_snapshot};
use crate::error::{TrainError, TrainResult};
use crate::label_source::LabelSource;
use crate::last_mile_reward::{
    PerceptionScore, StopPlace, perception_score, step_reward, stop_succeeds,
};
use crate::last_mile_task::LastMileTaskConfig;
use crate::objectnav_envs::Components;
use crate::train_config::TrainConfig;
use crate::vec_env::{EnvTimings, EpisodeStats, StepInfo, VecEnv};
use crate::viewpoint_expert::viewpoint_expert_action;
use aprr_agent::{Agent, Percept, RuleAgent};
use aprr_map::SemanticMap;
use aprr_perception::{Detections, Vocabulary};
use aprr_policy::{MapFields, NetConfig, ObsBatch, StepHistory, encode};
use aprr_sim::{
    EndReason, Env, Episode, EpisodeGeometry, HomeLibrary, PreparedEpisode, train_episode_prepared,
};
use aprr_sim_perception::{SimFrame, SimPerception, make_perception};
use aprr_types::{Action, Pose2};
use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// Train episodes of random starts are numbered from here (the STOP pool uses 0..).
const RANDOM_EPISODES: u64 = 1 << 32;
/// Poses tried for a random start before one with the target in view is given up.
const RANDOM_TRIES: usize = 64;

/// Where Rule* called STOP on a train episode, with its map.
pub struct StopStart {
    /// The train episode (index in the seed's stream).
    pub episode: u64,
    /// Rule*'s pose at its STOP (world frame).
    pub pose: Pose2,
    /// Rule*'s map at its STOP.
    pub map: SemanticMap,
}

/// What the environments share.
struct Shared {
    library: Arc<HomeLibrary>,
    task: LastMileTaskConfig,
    seed: u64,
    /// Fixed episodes, taken in turn (a hand-built home's); empty: the seed's train stream.
    episodes: Vec<Episode>,
    pool: Vec<StopStart>,
}

impl Shared {
    /// Episode `k` of the run's stream with its home and geometry.
    fn prepared(&self, k: u64) -> TrainResult<PreparedEpisode> {
        if self.episodes.is_empty() {
            return Ok(train_episode_prepared(&self.library, self.seed, k)?);
        }
        let episode = self.episodes[(k % self.episodes.len() as u64) as usize];
        let home = self.library.get(episode.split, episode.home.0)?;
        let geometry = EpisodeGeometry::for_episode(&home, &episode)?;
        Ok(PreparedEpisode {
            episode,
            home,
            geometry,
        })
    }
}

struct Slot {
    env: Env,
    detector: Box<dyn SimPerception>,
    map: Option<SemanticMap>,
    /// The map's field planners (the network's map fields), kept with their map.
    fields: MapFields,
    vocabulary: Vocabulary,
    detections: Detections,
    history: StepHistory,
    /// The start's number in the run's stream.
    start: u64,
    actions: Vec<Action>,
    distance: f32,
    score: PerceptionScore,
    episode_return: f32,
    sim_s: f64,
    perception_s: f64,
    expert: bool,
    expert_action: Action,
}

/// The last-mile training environments.
pub struct LastMileEnvs {
    shared: Arc<Shared>,
    next_start: u64,
    slots: Vec<Slot>,
}

impl LastMileEnvs {
    /// `config.num_envs` environments of `config.last_mile`'s task; first runs Rule* on
    /// `last_mile.stop_episodes` train episodes to gather its STOPs (in parallel; seconds per
    /// episode).
    pub fn new(config: &TrainConfig) -> TrainResult<Self> {
        let c = Components::read(&config.task)?;
        let library = Arc::new(HomeLibrary::new(c.sim.clone()));
        Self::build(config, &c, library, Vec::new())
    }

    /// As [`new`](Self::new) on fixed `episodes` of `library`'s homes (a hand-built one, say),
    /// taken in turn, instead of the train stream.
    pub fn on_episodes(
        config: &TrainConfig,
        library: Arc<HomeLibrary>,
        episodes: Vec<Episode>,
    ) -> TrainResult<Self> {
        let c = Components::read(&config.task)?;
        if episodes.is_empty() {
            return Err(TrainError::Config {
                field: "last-mile episodes".into(),
                message: "no episodes given".into(),
            });
        }
        Self::build(config, &c, library, episodes)
    }

    fn build(
        config: &TrainConfig,
        c: &Components,
        library: Arc<HomeLibrary>,
        episodes: Vec<Episode>,
    ) -> TrainResult<Self> {
        let mut shared = Shared {
            library: library.clone(),
            task: config.last_mile.clone(),
            seed: config.seed,
            episodes,
            pool: Vec::new(),
        };
        let t = Instant::now();
        shared.pool = gather_stops(&shared, c, config.last_mile.stop_episodes)?;
        if config.last_mile.stop_episodes > 0 {
            eprintln!(
                "last mile: {} Rule* STOPs from {} train episodes in {:.0} s",
                shared.pool.len(),
                config.last_mile.stop_episodes,
                t.elapsed().as_secs_f64()
            );
        }
        let shared = Arc::new(shared);
        let with_expert = config.imitation.env_steps > 0;
        let goal = shared.prepared(0)?.episode.goal;
        let mut slots = (0..config.num_envs)
            .map(|j| Slot::new(&library, c, &config.net, goal, j as u64, with_expert))
            .collect::<TrainResult<Vec<_>>>()?;
        slots
            .par_iter_mut()
            .try_for_each(|s| s.begin(&shared, s.start))?;
        Ok(Self {
            shared,
            next_start: config.num_envs as u64,
            slots,
        })
    }

    /// The gathered Rule* STOPs.
    pub fn stop_starts(&self) -> &[StopStart] {
        &self.shared.pool
    }
}

/// Runs Rule* on episodes `0..n` of the stream and keeps the STOPs (pose and map).
fn gather_stops(shared: &Shared, c: &Components, n: u32) -> TrainResult<Vec<StopStart>> {
    let found: Vec<Option<StopStart>> = (0..n as u64)
        .into_par_iter()
        .map(|k| rule_stop(shared, c, k))
        .collect::<TrainResult<_>>()?;
    Ok(found.into_iter().flatten().collect())
}

/// Rule*'s STOP on episode `k` of the stream, if it called one.
fn rule_stop(shared: &Shared, c: &Components, k: u64) -> TrainResult<Option<StopStart>> {
    let prepared = shared.prepared(k)?;
    let goal = prepared.episode.goal;
    let mut detector = make_perception(&c.perception)?;
    let mut env = Env::new(shared.library.clone());
    env.set_rgb(detector.reads_rgb());
    env.reset_prepared(prepared)?;
    detector.reset(start_seed(k));
    let mut agent = RuleAgent::new(c.rule.clone())?;
    agent.reset(goal);
    let vocabulary = Vocabulary::for_goal(goal);
    let mut detections = Detections::default();
    loop {
        let frame = SimFrame::of(&env).expect("a running episode");
        detector.detect(&frame, &vocabulary, &mut detections)?;
        let observation = env.observation().expect("a running episode");
        let action = agent.act(&Percept {
            observation,
            detections: &detections,
        });
        let r = env.step(action)?;
        match r.privileged.end {
            None => {}
            Some(EndReason::MaxSteps) => return Ok(None),
            Some(EndReason::Stop) => {
                let map = agent.semantic_map().cloned();
                return Ok(map.map(|map| StopStart {
                    episode: k,
                    pose: r.privileged.pose,
                    map,
                }));
            }
        }
    }
}

/// The seed of start `j`'s perception and sampling streams.
fn start_seed(j: u64) -> u64 {
    0x1a57_0000_0000_0000 ^ j
}

/// Where a start begins.
#[derive(Clone, Copy, Debug, PartialEq)]
enum StartKind {
    /// At pool STOP `i`, with its map.
    Pool(usize),
    /// Near a viewpoint of pool STOP `i`'s episode, with its map (a near miss).
    Near(usize),
    /// At a random pose on a fresh train episode, with a fresh map.
    Random,
}

/// What start `j` is (the draws of a run without near-miss starts are as before they existed).
fn plan(shared: &Shared, j: u64) -> (ChaCha8Rng, StartKind) {
    let mut rng = ChaCha8Rng::seed_from_u64(shared.seed ^ start_seed(j));
    let task = &shared.task;
    if shared.pool.is_empty() {
        return (rng, StartKind::Random);
    }
    let u = rng.random::<f32>();
    let kind = if u < task.stop_start_share {
        StartKind::Pool(rng.random_range(0..shared.pool.len()))
    } else if u < task.stop_start_share + task.near_start_share {
        StartKind::Near(rng.random_range(0..shared.pool.len()))
    } else {
        StartKind::Random
    };
    (rng, kind)
}

impl Slot {
    fn new(
        library: &Arc<HomeLibrary>,
        c: &Components,
        net: &NetConfig,
        goal: aprr_types::Goal,
        start: u64,
        expert: bool,
    ) -> TrainResult<Self> {
        let detector = make_perception(&c.perception)?;
        // Nothing in training reads colour unless the detector does: no shading then.
        let mut env = Env::new(library.clone());
        env.set_rgb(detector.reads_rgb());
        Ok(Self {
            env,
            detector,
            map: if net.map_size > 0 {
                Some(SemanticMap::new(c.map.clone())?)
            } else {
                None
            },
            fields: MapFields::default(),
            vocabulary: Vocabulary::for_goal(goal),
            detections: Detections::default(),
            history: StepHistory::default(),
            start,
            actions: Vec::new(),
            distance: 0.0,
            score: PerceptionScore::default(),
            episode_return: 0.0,
            sim_s: 0.0,
            perception_s: 0.0,
            expert,
            expert_action: Action::Stop,
        })
    }

    /// Begins start `j`: the episode, the pose, the map, the first percept.
    fn begin(&mut self, shared: &Shared, j: u64) -> TrainResult<()> {
        let t = Instant::now();
        let (mut rng, kind) = plan(shared, j);
        let k = match kind {
            StartKind::Pool(i) | StartKind::Near(i) => shared.pool[i].episode,
            StartKind::Random => RANDOM_EPISODES + j,
        };
        let prepared = shared.prepared(k)?;
        let goal = prepared.episode.goal;
        self.env.reset_prepared(prepared)?;
        self.env.set_turn_angle_deg(shared.task.turn_deg);
        match kind {
            StartKind::Pool(i) => {
                self.env.place(shared.pool[i].pose)?;
            }
            StartKind::Near(i) => {
                place_near(&mut self.env, &shared.task, shared.pool[i].pose, &mut rng)?
            }
            StartKind::Random => place_randomly(&mut self.env, &shared.task, &mut rng)?,
        }
        if let Some(m) = &mut self.map {
            match kind {
                StartKind::Pool(i) | StartKind::Near(i) => m.clone_from(&shared.pool[i].map),
                StartKind::Random => m.reset(),
            }
        }
        self.sim_s += t.elapsed().as_secs_f64();
        self.start = j;
        self.actions.clear();
        self.history = StepHistory::default();
        self.episode_return = 0.0;
        self.vocabulary = Vocabulary::for_goal(goal);
        self.detector.reset(start_seed(j));
        self.distance = self
            .env
            .privileged()
            .map_or(0.0, |p| p.geodesic_to_viewpoint);
        self.perceive(&shared.task)?;
        Ok(())
    }

    /// Runs the detector (and the map, the score, the teacher) on the current observation.
    fn perceive(&mut self, task: &LastMileTaskConfig) -> TrainResult<()> {
        let t = Instant::now();
        let obs = self.env.observation().expect("a running episode");
        let frame = SimFrame::of(&self.env).expect("a running episode");
        self.detector
            .detect(&frame, &self.vocabulary, &mut self.detections)?;
        if let Some(m) = &mut self.map {
            m.update(
                obs,
                &self.detections,
                &self.vocabulary,
                self.history.prev_action,
            )?;
        }
        self.score = perception_score(&self.detections, &self.vocabulary, &target_mask(&self.env));
        if self.expert {
            self.expert_action = viewpoint_expert_action(&self.env, task, task.turn_deg);
        }
        self.perception_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// One action: Eq. 7-9's reward, and whether the episode ended.
    fn act(&mut self, action: Action, task: &LastMileTaskConfig) -> TrainResult<StepInfo> {
        let t = Instant::now();
        let from = self.env.observation().expect("a running episode");
        self.history = StepHistory::after(action, from);
        let r = self.env.step(action)?;
        let p = r.privileged;
        self.sim_s += t.elapsed().as_secs_f64();
        self.actions.push(action);
        let budget_spent = self.actions.len() >= task.budget_steps as usize;
        let stopped = action == Action::Stop || (budget_spent && task.budget_ends_with_stop);
        let stop = stopped.then_some(StopPlace {
            distance_m: p.euclidean_to_viewpoint,
            yaw_error: p.viewpoint_yaw_error,
        });
        let before = self.score;
        let done = r.done || budget_spent;
        if !r.done {
            self.perceive(task)?;
        }
        let reward = step_reward(
            task,
            (self.distance, p.geodesic_to_viewpoint),
            (before, self.score),
            stop,
        );
        self.distance = p.geodesic_to_viewpoint;
        self.episode_return += reward;
        Ok(StepInfo {
            reward,
            done,
            episode: done.then_some(EpisodeStats {
                episode_return: self.episode_return,
                success: stop.is_some_and(|s| stop_succeeds(task, s)),
                steps: self.actions.len() as u32,
            }),
        })
    }
}

/// The ground-truth target mask of the current frame: the candidates' pixels, sorted.
fn target_mask(env: &Env) -> Vec<u32> {
    let Some(gt) = env.ground_truth() else {
        return Vec::new();
    };
    gt.instances
        .data
        .iter()
        .enumerate()
        .filter(|(_, id)| gt.candidates.contains(id))
        .map(|(i, _)| i as u32)
        .collect()
}

/// Places the agent 0.5-3 m from a random candidate, facing it within `random_heading_deg`,
/// on a pose from which the target is in view (the last of the tries when none is).
fn place_randomly(
    env: &mut Env,
    task: &LastMileTaskConfig,
    rng: &mut ChaCha8Rng,
) -> TrainResult<()> {
    let spread = task.random_heading_deg.to_radians();
    for _ in 0..RANDOM_TRIES {
        let (geometry, home) = (
            env.geometry().expect("running"),
            env.home().expect("running"),
        );
        let o = geometry.candidates[rng.random_range(0..geometry.candidates.len())];
        let centre = home.objects[o].center.truncate();
        let r = rng.random_range(task.random_min_m..=task.random_max_m);
        let p = centre + Vec2::from_angle(rng.random_range(0.0..std::f32::consts::TAU)) * r;
        if !home.nav.is_navigable(p) || !geometry.field.distance_at(p).is_finite() {
            continue;
        }
        let to = centre - p;
        let yaw = to.y.atan2(to.x) + rng.random_range(-spread..=spread);
        env.place(Pose2 {
            x: p.x,
            y: p.y,
            yaw,
        })?;
        if env.privileged().is_some_and(|q| q.target_coverage > 0.0) {
            return Ok(());
        }
    }
    Ok(())
}

/// Places the agent near a miss: at a random navigable pose whose geodesic distance to the
/// nearest viewpoint is within `near_min_m`-`near_max_m`, around a random viewpoint, heading
/// towards that viewpoint's candidate within `near_heading_deg`; at `fallback` (the pool STOP)
/// when no try lands in the band.
fn place_near(
    env: &mut Env,
    task: &LastMileTaskConfig,
    fallback: Pose2,
    rng: &mut ChaCha8Rng,
) -> TrainResult<()> {
    let spread = task.near_heading_deg.to_radians();
    let (geometry, home) = (
        env.geometry().expect("running"),
        env.home().expect("running"),
    );
    let mut pose = fallback;
    let tries = if geometry.viewpoints.is_empty() {
        0
    } else {
        RANDOM_TRIES
    };
    for _ in 0..tries {
        let v = &geometry.viewpoints[rng.random_range(0..geometry.viewpoints.len())];
        let r = rng.random_range(task.near_min_m..=task.near_max_m);
        let p = v.viewpoint.position
            + Vec2::from_angle(rng.random_range(0.0..std::f32::consts::TAU)) * r;
        let d = geometry.field.distance_at(p);
        if !home.nav.is_navigable(p) || !(task.near_min_m..=task.near_max_m).contains(&d) {
            continue;
        }
        let to = home.objects[v.object].center.truncate() - p;
        let yaw = to.y.atan2(to.x) + rng.random_range(-spread..=spread);
        pose = Pose2 {
            x: p.x,
            y: p.y,
            yaw,
        };
        break;
    }
    env.place(pose)?;
    Ok(())
}

impl VecEnv for LastMileEnvs {
    fn num_envs(&self) -> usize {
        self.slots.len()
    }

    fn observe(&mut self, config: &NetConfig, obs: &mut ObsBatch) -> TrainResult<()> {
        let slots = obs.slots_mut(config);
        self.slots.par_iter_mut().zip(slots).for_each(|(s, slot)| {
            let t = Instant::now();
            let observation = s.env.observation().expect("a running episode");
            let percept = Percept {
                observation,
                detections: &s.detections,
            };
            encode(
                config,
                &percept,
                &s.vocabulary,
                s.history,
                s.map.as_ref(),
                &mut s.fields,
                slot,
            );
            s.perception_s += t.elapsed().as_secs_f64();
        });
        Ok(())
    }

    fn step(&mut self, actions: &[Action], out: &mut [StepInfo]) -> TrainResult<()> {
        let shared = self.shared.clone();
        let infos: Vec<TrainResult<StepInfo>> = self
            .slots
            .par_iter_mut()
            .zip(actions)
            .map(|(s, &a)| s.act(a, &shared.task))
            .collect();
        let mut restarts = Vec::new();
        for (i, (info, o)) in infos.into_iter().zip(out.iter_mut()).enumerate() {
            *o = info?;
            if o.done {
                restarts.push((i, self.next_start));
                self.next_start += 1;
            }
        }
        let mut starting: Vec<(&mut Slot, u64)> = Vec::with_capacity(restarts.len());
        for (i, s) in self.slots.iter_mut().enumerate() {
            if let Some(&(_, j)) = restarts.iter().find(|(r, _)| *r == i) {
                starting.push((s, j));
            }
        }
        starting
            .into_par_iter()
            .try_for_each(|(s, j)| s.begin(&shared, j))
    }

    fn snapshot(&self) -> serde_json::Value {
        let plans = self
            .slots
            .iter()
            .map(|s| (s.start, s.episode_return, s.actions.as_slice()));
        write_snapshot("next_start", self.next_start, "start", plans)
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> TrainResult<()> {
        let keys = ("next_start", "start");
        let (next, plans) = read_snapshot(snapshot, "last-mile", keys, self.slots.len())?;
        let shared = self.shared.clone();
        self.slots
            .par_iter_mut()
            .zip(plans)
            .try_for_each(|(s, plan)| {
                s.begin(&shared, plan.number)?;
                for &a in &plan.actions {
                    if s.act(a, &shared.task)?.done {
                        return Err(TrainError::Config {
                            field: "last-mile snapshot".into(),
                            message: format!("start {} ended while replaying", plan.number),
                        });
                    }
                }
                s.episode_return = plan.episode_return;
                Ok(())
            })?;
        self.next_start = next;
        Ok(())
    }

    fn timings(&self) -> EnvTimings {
        EnvTimings {
            sim_s: self.slots.iter().map(|s| s.sim_s).sum(),
            perception_s: self.slots.iter().map(|s| s.perception_s).sum(),
        }
    }
}

impl LabelSource for LastMileEnvs {
    fn expert_actions(&self, out: &mut [Action]) -> bool {
        if self.slots.iter().any(|s| !s.expert) {
            return false;
        }
        for (a, s) in out.iter_mut().zip(&self.slots) {
            *a = s.expert_action;
        }
        true
    }

    /// The evaluator's success check (the STOP head's label: what SR counts), not Eq. 9's
    /// stricter oriented one that the reward pays for.
    fn stop_successes(&self, out: &mut [bool]) -> bool {
        for (o, s) in out.iter_mut().zip(&self.slots) {
            *o = s.env.privileged().is_some_and(|p| p.success_if_stopped);
        }
        true
    }

    fn release_expert(&mut self) {
        for s in &mut self.slots {
            s.expert = false;
        }
    }
}

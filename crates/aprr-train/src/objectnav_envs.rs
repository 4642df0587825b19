//! N ObjectNav environments on the `train` split, stepped in parallel (rayon), each with its own
//! perception (and semantic map when the network reads one), with auto-reset and habitat's
//! nav-to-object reward (`objectnav_reward.rs`; APRR's stages: `explore_reward.rs`). Ground
//! truth reaches only the reward and the `gt` detector.

use crate::env_snapshot::{read_snapshot, write_snapshot};
use crate::error::{TrainError, TrainResult};
use crate::explore_reward::{ExploreRewardConfig, ExploreStep, explore_reward};
use crate::label_source::LabelSource;
use crate::objectnav_reward::{GoalProgress, StepEnd, objectnav_reward};
use crate::train_config::{TaskConfig, TaskKind, TrainConfig};
use crate::vec_env::{EnvTimings, EpisodeStats, StepInfo, VecEnv};
use aprr_agent::{Agent, Percept, RuleAgent, RuleConfig};
use aprr_map::MapFile;
use aprr_map::{Channel, MapConfig, SemanticMap};
use aprr_perception::{Detections, Vocabulary};
use aprr_policy::{MapFields, NetConfig, ObsBatch, ObsSlot, StepHistory, encode};
use aprr_sim::{Env, Episode, HomeLibrary, SimConfig, train_episode, train_episode_prepared};
use aprr_sim_perception::{
    PerceptionConfig, SimDetectorConfig, SimFrame, SimPerception, make_perception,
};
use aprr_types::Action;
use rayon::prelude::*;
use std::sync::Arc;
use std::time::Instant;

/// The seed of an episode's perception stream (a function of the episode alone).
fn perception_seed(episode: &Episode) -> u64 {
    0x7ea1_0000_0000_0000 ^ episode.id.0 as u64
}

struct Slot {
    env: Env,
    detector: Box<dyn SimPerception>,
    map: Option<SemanticMap>,
    /// The map's field planners (the network's map fields), kept with their map.
    fields: MapFields,
    vocabulary: Vocabulary,
    detections: Detections,
    /// The previous action and the pose it was taken from.
    history: StepHistory,
    episode: u64,
    actions: Vec<Action>,
    /// The distance and heading to the nearest viewpoint after the latest step (the reward's).
    progress: GoalProgress,
    episode_return: f32,
    sim_s: f64,
    perception_s: f64,
    /// Rule*, run on the same percepts, when behaviour cloning needs an expert.
    expert: Option<RuleAgent>,
    expert_action: Action,
    /// The expert's label is STOP wherever stopping would succeed (`imitation.stop_on_success`).
    stop_on_success: bool,
    /// APRR's tasks: the map's start-receptacle cells and explored area (m^2) before the step.
    map_counts: (usize, f32),
}

/// The components' configs a task names (`task.sim_config`, ...; the defaults where `""`).
pub(crate) struct Components {
    pub(crate) sim: SimConfig,
    pub(crate) map: MapConfig,
    pub(crate) rule: RuleConfig,
    pub(crate) perception: PerceptionConfig,
}

impl Components {
    pub(crate) fn read(task: &TaskConfig) -> TrainResult<Self> {
        let path = |p: &str| (!p.is_empty()).then(|| std::path::PathBuf::from(p));
        let mut sim = match path(&task.sim_config) {
            Some(p) => SimConfig::from_toml_file(&p)?,
            None => SimConfig::default(),
        };
        sim.episode.max_steps = task.max_steps;
        let map = match path(&task.map_config) {
            Some(p) => MapFile::from_toml_file(&p)?.map,
            None => MapConfig::default(),
        };
        let rule = match path(&task.rule_config) {
            Some(p) => RuleConfig::from_toml_file(&p)?,
            None => RuleConfig::default(),
        };
        let mode = task.perception;
        let sim_detector = match path(&task.detector_config) {
            Some(p) => SimDetectorConfig::from_toml_file(&p)?,
            None => SimDetectorConfig::default(),
        };
        Ok(Self {
            sim,
            map,
            rule,
            perception: PerceptionConfig {
                sim_detector,
                ..PerceptionConfig::of_mode(mode)
            },
        })
    }
}

/// The training environments.
pub struct ObjectNavEnvs {
    library: Arc<HomeLibrary>,
    task: TaskConfig,
    explore: ExploreRewardConfig,
    seed: u64,
    next_episode: u64,
    slots: Vec<Slot>,
    /// The observations after the last step, encoded in that step's parallel pass (one pass per
    /// step instead of a second one in `observe`), for the network config `observe` last got.
    next_obs: Option<(NetConfig, ObsBatch)>,
    /// `next_obs` holds every environment's current observation.
    next_ready: bool,
}

impl ObjectNavEnvs {
    /// `config.num_envs` environments on the train episode stream of `config.seed`, with the
    /// network's map branch deciding whether each keeps a semantic map; with behaviour cloning
    /// (`imitation.env_steps > 0`) each also runs Rule* on its percepts, as the expert.
    pub fn new(config: &TrainConfig) -> TrainResult<Self> {
        let (n, task, net, seed) = (
            config.num_envs,
            config.task.clone(),
            &config.net,
            config.seed,
        );
        // APRR's stage 2 runs Rule* as its Rule Model throughout.
        let with_expert =
            config.imitation.env_steps > 0 || config.task.kind == TaskKind::AprrStage2;
        // APRR's rewards read the agent's own map.
        let with_map = net.map_size > 0 || task.kind.is_aprr();
        let c = Components::read(&task)?;
        let library = Arc::new(HomeLibrary::new(c.sim.clone()));
        let episodes: Vec<Episode> = (0..n as u64)
            .map(|k| train_episode(&library, seed, k))
            .collect::<Result<_, _>>()?;
        let mut slots = Vec::with_capacity(n);
        for episode in &episodes {
            let detector = make_perception(&c.perception)?;
            let map = if with_map {
                Some(SemanticMap::new(c.map.clone())?)
            } else {
                None
            };
            // Nothing in training reads colour unless the detector does: no shading then.
            let mut env = Env::new(library.clone());
            env.set_rgb(detector.reads_rgb());
            slots.push(Slot {
                env,
                detector,
                map,
                fields: MapFields::default(),
                vocabulary: Vocabulary::for_goal(episode.goal),
                detections: Detections::default(),
                history: StepHistory::default(),
                episode: episode.id.0 as u64,
                actions: Vec::new(),
                progress: GoalProgress::default(),
                episode_return: 0.0,
                sim_s: 0.0,
                perception_s: 0.0,
                expert: if with_expert {
                    Some(RuleAgent::new(c.rule.clone())?)
                } else {
                    None
                },
                expert_action: Action::Stop,
                stop_on_success: config.imitation.stop_on_success,
                map_counts: (0, 0.0),
            });
        }
        slots
            .par_iter_mut()
            .try_for_each(|s| s.start(&library, seed, s.episode))?;
        Ok(Self {
            library,
            task,
            explore: config.explore_reward.clone(),
            seed,
            next_episode: n as u64,
            slots,
            next_obs: None,
            next_ready: false,
        })
    }

    /// Environment `i`'s Rule Model (APRR stage 2; `None` without an expert): its choice for
    /// the current observation, that choice as a distribution (A_rule) and its own map.
    pub fn rule_model(&self, i: usize) -> Option<(Action, [f32; 4], &SemanticMap)> {
        let s = &self.slots[i];
        let e = s.expert.as_ref()?;
        Some((s.expert_action, e.action_distribution()?, e.map()))
    }

    /// Steps taken so far in environment `i`'s episode.
    pub fn episode_steps(&self, i: usize) -> usize {
        self.slots[i].actions.len()
    }

    fn take_episode(&mut self) -> u64 {
        let k = self.next_episode;
        self.next_episode += 1;
        k
    }
}

impl Slot {
    /// Resets to train episode `k` and perceives its first observation.
    fn start(&mut self, library: &HomeLibrary, seed: u64, k: u64) -> TrainResult<()> {
        let t = Instant::now();
        let prepared = train_episode_prepared(library, seed, k)?;
        let episode = prepared.episode;
        self.env.reset_prepared(prepared)?;
        self.sim_s += t.elapsed().as_secs_f64();
        self.episode = k;
        self.actions.clear();
        self.history = StepHistory::default();
        self.episode_return = 0.0;
        self.vocabulary = Vocabulary::for_goal(episode.goal);
        self.detector.reset(perception_seed(&episode));
        if let Some(m) = &mut self.map {
            m.reset();
        }
        if let Some(e) = &mut self.expert {
            e.reset(episode.goal);
        }
        self.progress = self
            .env
            .privileged()
            .map_or_else(GoalProgress::default, |p| GoalProgress::of(&p));
        self.perceive()?;
        self.map_counts = self.count_map();
        Ok(())
    }

    /// Runs the detector (and the map) on the current observation.
    fn perceive(&mut self) -> TrainResult<()> {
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
        if let Some(e) = &mut self.expert {
            self.expert_action = e.act(&Percept {
                observation: obs,
                detections: &self.detections,
            });
            // Training labels may use ground truth: the simulator knows where a STOP succeeds.
            let succeeds = self.env.privileged().is_some_and(|p| p.success_if_stopped);
            if self.stop_on_success && succeeds {
                self.expert_action = Action::Stop;
            }
        }
        self.perception_s += t.elapsed().as_secs_f64();
        Ok(())
    }

    /// One action: the reward, and whether the episode ended (then with its statistics).
    fn act(
        &mut self,
        action: Action,
        task: &TaskConfig,
        explore: &ExploreRewardConfig,
    ) -> TrainResult<StepInfo> {
        let t = Instant::now();
        let from = self.env.observation().expect("a running episode");
        self.history = StepHistory::after(action, from);
        let r = self.env.step(action)?;
        let p = r.privileged;
        let done = r.done;
        self.sim_s += t.elapsed().as_secs_f64();
        self.actions.push(action);
        if let Some(e) = &mut self.expert {
            e.executed(action);
        }
        let end = StepEnd::of(&p);
        let success = end == StepEnd::Succeeded;
        let before = self.progress;
        self.progress = GoalProgress::of(&p);
        if !done {
            self.perceive()?;
        }
        let reward = if task.kind.is_aprr() {
            let (receptacle_cells_before, explored_before_m2) = self.map_counts;
            self.map_counts = self.count_map();
            let step = ExploreStep {
                geodesic_before: before.geodesic_m,
                geodesic_after: p.geodesic_to_viewpoint,
                receptacle_cells_before,
                receptacle_cells_after: self.map_counts.0,
                explored_before_m2,
                explored_after_m2: self.map_counts.1,
                stopped: end != StepEnd::NotStopped,
                distance_to_target: p.distance_to_candidate,
            };
            let stage2 = task.kind == TaskKind::AprrStage2;
            explore_reward(
                explore,
                task.slack_reward,
                task.distance_weight,
                stage2,
                &step,
            )
        } else {
            objectnav_reward(task, before, self.progress, end)
        };
        self.episode_return += reward;
        Ok(StepInfo {
            reward,
            done,
            episode: done.then_some(EpisodeStats {
                episode_return: self.episode_return,
                success,
                steps: p.steps,
            }),
        })
    }

    /// The map's start-receptacle cells and explored area (m^2); zeros without a map.
    fn count_map(&self) -> (usize, f32) {
        self.map.as_ref().map_or((0, 0.0), |m| {
            let cell = m.config().cell_m;
            let explored = m.count_cells(Channel::Explored) as f32 * cell * cell;
            (m.count_cells(Channel::StartReceptacle), explored)
        })
    }

    /// Encodes the current observation into `slot`.
    fn encode_into(&mut self, config: &NetConfig, slot: ObsSlot<'_>) {
        let t = Instant::now();
        let observation = self.env.observation().expect("a running episode");
        let percept = Percept {
            observation,
            detections: &self.detections,
        };
        let (map, fields) = (self.map.as_ref(), &mut self.fields);
        // APRR: the frontier field often asks for the march the Rule Model just ran.
        fields.borrow_march(self.expert.as_mut().and_then(RuleAgent::lend_march));
        encode(
            config,
            &percept,
            &self.vocabulary,
            self.history,
            map,
            fields,
            slot,
        );
        if let (Some(e), Some(march)) = (&mut self.expert, fields.return_march()) {
            e.take_back_march(march);
        }
        self.perception_s += t.elapsed().as_secs_f64();
    }

    /// Replays `actions` from the start of episode `k` (resuming a run).
    fn replay(
        &mut self,
        library: &HomeLibrary,
        seed: u64,
        k: u64,
        actions: &[Action],
        task: &TaskConfig,
        explore: &ExploreRewardConfig,
    ) -> TrainResult<()> {
        self.start(library, seed, k)?;
        for &a in actions {
            if self.act(a, task, explore)?.done {
                return Err(TrainError::Config {
                    field: "objectnav snapshot".into(),
                    message: format!(
                        "episode {k} ended while replaying {} actions",
                        actions.len()
                    ),
                });
            }
        }
        Ok(())
    }
}

impl VecEnv for ObjectNavEnvs {
    fn num_envs(&self) -> usize {
        self.slots.len()
    }

    fn observe(&mut self, config: &NetConfig, obs: &mut ObsBatch) -> TrainResult<()> {
        if let Some((c, next)) = &self.next_obs
            && self.next_ready
            && c == config
        {
            // Encoded by the last step from the state it left, which nothing has changed since.
            obs.clone_from(next);
            return Ok(());
        }
        let slots = obs.slots_mut(config);
        self.slots
            .par_iter_mut()
            .zip(slots)
            .for_each(|(s, slot)| s.encode_into(config, slot));
        if self.next_obs.as_ref().is_none_or(|(c, _)| c != config) {
            self.next_obs = Some((config.clone(), ObsBatch::zeros(config, self.slots.len())));
        }
        Ok(())
    }

    fn step(&mut self, actions: &[Action], out: &mut [StepInfo]) -> TrainResult<()> {
        let (task, explore) = (self.task.clone(), self.explore.clone());
        self.next_ready = false;
        let mut next = self.next_obs.take();
        // Each environment's view of the next observation, with the config to encode it by.
        let views: Vec<Option<(&NetConfig, ObsSlot<'_>)>> = match &mut next {
            Some((c, batch)) => {
                let c = &*c;
                batch
                    .slots_mut(c)
                    .into_iter()
                    .map(|v| Some((c, v)))
                    .collect()
            }
            None => (0..self.slots.len()).map(|_| None).collect(),
        };
        // Each environment steps and, unless its episode ended, encodes its next observation.
        type Stepped<'a> = (StepInfo, Option<(&'a NetConfig, ObsSlot<'a>)>);
        let stepped: Vec<TrainResult<Stepped<'_>>> = self
            .slots
            .par_iter_mut()
            .zip(actions)
            .zip(views)
            .map(|((s, &a), view)| {
                let info = s.act(a, &task, &explore)?;
                match view {
                    Some((c, view)) if !info.done => {
                        s.encode_into(c, view);
                        Ok((info, None))
                    }
                    view => Ok((info, view)),
                }
            })
            .collect();
        let mut restarts = Vec::new();
        for (i, (r, o)) in stepped.into_iter().zip(out.iter_mut()).enumerate() {
            let (info, view) = r?;
            *o = info;
            if o.done {
                restarts.push((i, self.take_episode(), view));
            }
        }
        let (library, seed) = (self.library.clone(), self.seed);
        let mut starting = Vec::with_capacity(restarts.len());
        let mut it = restarts.into_iter().peekable();
        for (i, s) in self.slots.iter_mut().enumerate() {
            if let Some((_, k, view)) = it.next_if(|r| r.0 == i) {
                starting.push((s, k, view));
            }
        }
        starting.into_par_iter().try_for_each(|(s, k, view)| {
            s.start(&library, seed, k)?;
            if let Some((c, view)) = view {
                s.encode_into(c, view);
            }
            Ok::<(), TrainError>(())
        })?;
        self.next_ready = next.is_some();
        self.next_obs = next;
        Ok(())
    }

    fn snapshot(&self) -> serde_json::Value {
        let plans = self
            .slots
            .iter()
            .map(|s| (s.episode, s.episode_return, s.actions.as_slice()));
        write_snapshot("next_episode", self.next_episode, "episode", plans)
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> TrainResult<()> {
        let keys = ("next_episode", "episode");
        self.next_ready = false;
        let (next, plans) = read_snapshot(snapshot, "objectnav", keys, self.slots.len())?;
        let (library, seed, task) = (self.library.clone(), self.seed, self.task.clone());
        let explore = self.explore.clone();
        self.slots
            .par_iter_mut()
            .zip(plans)
            .try_for_each(|(s, plan)| {
                s.replay(&library, seed, plan.number, &plan.actions, &task, &explore)?;
                s.episode_return = plan.episode_return;
                Ok::<(), TrainError>(())
            })?;
        self.next_episode = next;
        Ok(())
    }

    fn timings(&self) -> EnvTimings {
        EnvTimings {
            sim_s: self.slots.iter().map(|s| s.sim_s).sum(),
            perception_s: self.slots.iter().map(|s| s.perception_s).sum(),
        }
    }
}

impl LabelSource for ObjectNavEnvs {
    fn expert_actions(&self, out: &mut [Action]) -> bool {
        if self.slots.iter().any(|s| s.expert.is_none()) {
            return false;
        }
        for (a, s) in out.iter_mut().zip(&self.slots) {
            *a = s.expert_action;
        }
        true
    }

    fn stop_successes(&self, out: &mut [bool]) -> bool {
        for (o, s) in out.iter_mut().zip(&self.slots) {
            *o = s.env.privileged().is_some_and(|p| p.success_if_stopped);
        }
        true
    }

    fn release_expert(&mut self) {
        for s in &mut self.slots {
            s.expert = None;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With `imitation.stop_on_success`, the label is STOP exactly where the simulator says a STOP
    /// succeeds (and where Rule* stops); driven by its labels, the episode ends in a success.
    #[test]
    fn stop_labels_follow_the_success_check() {
        let config = TrainConfig {
            num_envs: 1,
            optimizer: crate::OptimizerConfig {
                minibatches: 1,
                ..Default::default()
            },
            imitation: crate::ImitationConfig {
                env_steps: 1,
                stop_on_success: true,
                ..Default::default()
            },
            ..TrainConfig::default()
        };
        let mut envs = ObjectNavEnvs::new(&config).unwrap();
        let (mut obs, mut infos) = (ObsBatch::zeros(&config.net, 1), vec![StepInfo::default()]);
        let mut label = [Action::Stop];
        let mut success_states = 0;
        for _ in 0..config.task.max_steps {
            envs.observe(&config.net, &mut obs).unwrap();
            assert!(envs.expert_actions(&mut label));
            let s = &envs.slots[0];
            if s.env.privileged().unwrap().success_if_stopped {
                success_states += 1;
                assert_eq!(label[0], Action::Stop);
            }
            envs.step(&label, &mut infos).unwrap();
            if infos[0].done {
                break;
            }
        }
        assert_eq!(
            success_states, 1,
            "the first success state ends the episode"
        );
        assert!(infos[0].done && infos[0].episode.unwrap().success);
    }
}

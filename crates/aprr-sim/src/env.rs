//! The environment API: `reset(episode) -> Observation`, `step(action) -> StepResult`.
//!
//! The observation is what an agent may see. Everything ground truth (the world pose, geodesic
//! distances, target coverage, collisions, the instance-id image) is in [`Privileged`] or behind
//! [`Env::ground_truth`], which only evaluation, training rewards and the `gt` perception mode
//! read.

use crate::camera::Camera;
use crate::config::SimConfig;
use crate::episode::{Episode, EpisodeGeometry};
use crate::error::{SimError, SimResult};
use crate::frame::{Frame, InstanceImage};
use crate::home::Home;
use crate::home_library::HomeLibrary;
use crate::renderer::Renderer;
use crate::scene::Scene;
use aprr_types::{Action, InstanceId, Observation, Pose2, wrap_angle};
use glam::Vec2;
use std::sync::Arc;

/// Why an episode ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EndReason {
    /// The agent called STOP.
    Stop,
    /// The step limit was reached.
    MaxSteps,
}

/// Privileged per-step information for metrics and rewards (never for agents).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Privileged {
    /// Agent pose in the home's world frame (m, rad).
    pub pose: Pose2,
    /// Whether this step's MOVE_FORWARD was rejected by a collision.
    pub collided: bool,
    /// Collisions so far in the episode.
    pub collisions: u32,
    /// Geodesic distance to the nearest viewpoint (m; habitat's DistanceToGoal, DTG-geo).
    pub geodesic_to_viewpoint: f32,
    /// Euclidean distance to the nearest viewpoint (m).
    pub euclidean_to_viewpoint: f32,
    /// |yaw - theta_v| of that nearest viewpoint (rad).
    pub viewpoint_yaw_error: f32,
    /// Euclidean floor-plane distance to the centre of the nearest candidate (m; paper's DTG).
    pub distance_to_candidate: f32,
    /// Largest fraction of the current frame covered by one candidate's ground-truth mask.
    pub target_coverage: f32,
    /// Within the success distance of a viewpoint with the target covering enough of the frame:
    /// STOP now would succeed.
    pub success_if_stopped: bool,
    /// As `success_if_stopped`, and facing within the oriented-success angle (paper Eq. 9).
    pub oriented_if_stopped: bool,
    /// Steps taken.
    pub steps: u32,
    /// Set when the episode has ended.
    pub end: Option<EndReason>,
}

/// The result of one step.
#[derive(Debug)]
pub struct StepResult<'a> {
    /// What the agent sees after the action.
    pub observation: &'a Observation,
    /// Whether the episode has ended (STOP or the step limit).
    pub done: bool,
    /// Ground truth for metrics and rewards.
    pub privileged: Privileged,
}

/// Ground truth of the current frame: for the `gt` perception mode and for evaluation.
#[derive(Clone, Copy, Debug)]
pub struct GroundTruth<'a> {
    /// Instance id per pixel, `[H, W]`.
    pub instances: &'a InstanceImage,
    /// The scene, whose instance table gives each id's kind and category.
    pub scene: &'a Scene,
    /// Candidate instances of the episode's goal.
    pub candidates: &'a [InstanceId],
    /// The camera the frame was rendered with (for silhouettes and projections).
    pub camera: Camera,
}

#[derive(Clone)]
struct Running {
    episode: Episode,
    home: Arc<Home>,
    geometry: EpisodeGeometry,
    candidate_ids: Vec<InstanceId>,
    pose: Pose2,
    privileged: Privileged,
}

/// One simulated robot in one episode at a time. A clone is the same episode at the same step
/// (it goes on independently: to branch an episode).
#[derive(Clone)]
pub struct Env {
    library: Arc<HomeLibrary>,
    config: SimConfig,
    turn_rad: f32,
    renderer: Renderer,
    frame: Frame,
    observation: Option<Observation>,
    running: Option<Running>,
    /// Observations carry colour ([`Env::set_rgb`]).
    rgb: bool,
}

impl Env {
    /// An environment over the homes of `library`, with the library's configuration.
    pub fn new(library: Arc<HomeLibrary>) -> Self {
        let config = library.config().clone();
        Self::with_config(library, config)
    }

    /// An environment rendering and moving with `config` (the homes keep the library's).
    pub fn with_config(library: Arc<HomeLibrary>, config: SimConfig) -> Self {
        let turn_rad = config.nav.turn_deg.to_radians();
        Self {
            library,
            config,
            turn_rad,
            renderer: Renderer::new(),
            frame: Frame::default(),
            observation: None,
            running: None,
            rgb: true,
        }
    }

    /// Whether observations carry colour (the default). Off, the renderer skips shading and every
    /// observation's `rgb` is black (its size unchanged); depth, instance ids, poses and every
    /// measurement are the same bit for bit. For consumers that never read colour: the `gt` and
    /// simulated detectors, the agents and the policies.
    pub fn set_rgb(&mut self, on: bool) {
        if self.rgb && !on {
            self.frame.rgb.data.fill(0);
            if let Some(obs) = self.observation.as_mut() {
                obs.rgb.data.fill(0);
            }
        }
        self.rgb = on;
    }

    /// Whether observations carry colour ([`Env::set_rgb`]).
    pub fn rgb(&self) -> bool {
        self.rgb
    }

    /// The configuration in use.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Changes the turn angle (e.g. 15 deg for the last mile, paper Sec. 3.5), degrees.
    pub fn set_turn_angle_deg(&mut self, deg: f32) {
        self.turn_rad = deg.to_radians();
    }

    /// Starts `episode`: builds its geometry (candidates, viewpoints, geodesic field) and returns
    /// the first observation.
    pub fn reset(&mut self, episode: &Episode) -> SimResult<&Observation> {
        let home = self.library.get(episode.split, episode.home.0)?;
        let geometry = EpisodeGeometry::for_episode(&home, episode)?;
        self.start(home, geometry, episode)
    }

    /// Starts an episode whose home and geometry are at hand (from
    /// [`crate::train_episode_prepared`]), skipping their lookup and computation.
    pub fn reset_prepared(&mut self, prepared: crate::PreparedEpisode) -> SimResult<&Observation> {
        let p = glam::Vec2::new(prepared.episode.start.x, prepared.episode.start.y);
        if !prepared.geometry.field.distance_at(p).is_finite() {
            return Err(crate::SimError::Episode {
                episode: prepared.episode.id.0,
                message: "no path from the start to any viewpoint".into(),
            });
        }
        let episode = prepared.episode;
        self.start(prepared.home, prepared.geometry, &episode)
    }

    /// Starts `episode` in a given home (a hand-built one, say) instead of the library's. The start
    /// need not connect to a viewpoint: hand-built homes may pose unsolvable episodes on purpose.
    pub fn reset_in(&mut self, home: Arc<Home>, episode: &Episode) -> SimResult<&Observation> {
        let geometry = EpisodeGeometry::for_episode_unchecked_path(&home, episode)?;
        self.start(home, geometry, episode)
    }

    fn start(
        &mut self,
        home: Arc<Home>,
        geometry: EpisodeGeometry,
        episode: &Episode,
    ) -> SimResult<&Observation> {
        let candidate_ids = geometry
            .candidates
            .iter()
            .map(|&o| home.objects[o].id)
            .collect();
        self.turn_rad = self.config.nav.turn_deg.to_radians();
        let privileged = Privileged {
            pose: episode.start,
            collided: false,
            collisions: 0,
            geodesic_to_viewpoint: 0.0,
            euclidean_to_viewpoint: 0.0,
            viewpoint_yaw_error: 0.0,
            distance_to_candidate: 0.0,
            target_coverage: 0.0,
            success_if_stopped: false,
            oriented_if_stopped: false,
            steps: 0,
            end: None,
        };
        self.running = Some(Running {
            episode: *episode,
            home,
            geometry,
            candidate_ids,
            pose: episode.start,
            privileged,
        });
        self.observe();
        Ok(self
            .observation
            .as_ref()
            .expect("observe sets the observation"))
    }

    /// Applies `action` and returns the new observation with the privileged information.
    pub fn step(&mut self, action: Action) -> SimResult<StepResult<'_>> {
        let forward = self.config.nav.forward_m;
        let max_steps = self.config.episode.max_steps;
        let turn = self.turn_rad;
        let run = self
            .running
            .as_mut()
            .ok_or(SimError::NotRunning("before reset"))?;
        if run.privileged.end.is_some() {
            return Err(SimError::NotRunning("after the episode ended; call reset"));
        }
        let p = &mut run.privileged;
        p.collided = false;
        match action {
            Action::Stop => p.end = Some(crate::env::EndReason::Stop),
            Action::TurnLeft => run.pose.yaw = wrap_angle(run.pose.yaw + turn),
            Action::TurnRight => run.pose.yaw = wrap_angle(run.pose.yaw - turn),
            Action::MoveForward => {
                let from = Vec2::new(run.pose.x, run.pose.y);
                let to = from + Vec2::from_angle(run.pose.yaw) * forward;
                if run.home.nav.segment_is_free(from, to) {
                    (run.pose.x, run.pose.y) = (to.x, to.y);
                } else {
                    p.collided = true;
                    p.collisions += 1;
                }
            }
        }
        p.steps += 1;
        if p.end.is_none() && p.steps >= max_steps {
            p.end = Some(EndReason::MaxSteps);
        }
        self.observe();
        let run = self.running.as_ref().expect("running");
        Ok(StepResult {
            observation: self
                .observation
                .as_ref()
                .expect("observe sets the observation"),
            done: run.privileged.end.is_some(),
            privileged: run.privileged,
        })
    }

    /// Moves the agent to `pose` (world frame) within the running episode and renders it: the
    /// episode, its GPS frame (relative to the episode's start) and the step count stay. For
    /// training starts only (the last mile from a chosen pose); evaluation never calls it.
    pub fn place(&mut self, pose: Pose2) -> SimResult<&Observation> {
        let run = self
            .running
            .as_mut()
            .ok_or(SimError::NotRunning("before reset"))?;
        if !run.home.nav.is_navigable(Vec2::new(pose.x, pose.y)) {
            return Err(SimError::Episode {
                episode: run.episode.id.0,
                message: format!(
                    "cannot place the agent at ({}, {}): not navigable",
                    pose.x, pose.y
                ),
            });
        }
        run.pose = Pose2 {
            yaw: wrap_angle(pose.yaw),
            ..pose
        };
        self.observe();
        Ok(self
            .observation
            .as_ref()
            .expect("observe sets the observation"))
    }

    /// The latest observation, if an episode has been reset.
    pub fn observation(&self) -> Option<&Observation> {
        self.observation.as_ref()
    }

    /// The running episode, if any.
    pub fn episode(&self) -> Option<&Episode> {
        self.running.as_ref().map(|r| &r.episode)
    }

    /// The current home, if an episode runs.
    pub fn home(&self) -> Option<&Arc<Home>> {
        self.running.as_ref().map(|r| &r.home)
    }

    /// The current episode's privileged geometry (candidates, viewpoints, geodesic field).
    pub fn geometry(&self) -> Option<&EpisodeGeometry> {
        self.running.as_ref().map(|r| &r.geometry)
    }

    /// The latest privileged information.
    pub fn privileged(&self) -> Option<Privileged> {
        self.running.as_ref().map(|r| r.privileged)
    }

    /// Ground truth of the latest frame.
    pub fn ground_truth(&self) -> Option<GroundTruth<'_>> {
        let r = self.running.as_ref()?;
        Some(GroundTruth {
            instances: &self.frame.instances,
            scene: &r.home.scene,
            candidates: &r.candidate_ids,
            camera: Camera::from_agent(&self.config.camera, r.pose),
        })
    }

    /// Renders the current pose, refreshes the observation and the privileged measurements.
    fn observe(&mut self) {
        let run = self
            .running
            .as_mut()
            .expect("observe needs a running episode");
        let camera = Camera::from_agent(&self.config.camera, run.pose);
        if self.rgb {
            self.renderer
                .render(&run.home.scene, &camera, &mut self.frame);
        } else {
            self.renderer
                .render_without_rgb(&run.home.scene, &camera, &mut self.frame);
        }
        let (forward, left, yaw) = run.episode.start.relative(&run.pose);
        let frame = &mut self.frame;
        let obs = self.observation.get_or_insert_with(|| Observation {
            rgb: frame.rgb.clone(),
            depth: frame.depth.clone(),
            gps: [0.0; 2],
            compass: 0.0,
            goal: run.episode.goal,
            step: 0,
        });
        // The frame's colour and depth become the observation's, and the observation's previous
        // buffers (of the same size) are rendered over next time: the renderer writes every
        // pixel, so nothing is copied.
        std::mem::swap(&mut obs.rgb, &mut frame.rgb);
        std::mem::swap(&mut obs.depth, &mut frame.depth);
        obs.gps = [forward, left];
        obs.compass = yaw;
        obs.goal = run.episode.goal;
        obs.step = run.privileged.steps;
        measure(run, &self.frame.instances, &self.config);
    }
}

/// Fills the distance, coverage and success fields of the privileged information.
fn measure(run: &mut Running, instances: &InstanceImage, config: &SimConfig) {
    let pos = Vec2::new(run.pose.x, run.pose.y);
    let p = &mut run.privileged;
    p.pose = run.pose;
    p.geodesic_to_viewpoint = run.geometry.field.distance_at(pos);
    if let Some((d, v)) = run.geometry.nearest_viewpoint(pos) {
        p.euclidean_to_viewpoint = d;
        p.viewpoint_yaw_error = wrap_angle(run.pose.yaw - v.viewpoint.yaw).abs();
    }
    p.distance_to_candidate = run
        .geometry
        .candidates
        .iter()
        .map(|&o| (run.home.objects[o].center.truncate() - pos).length())
        .fold(f32::INFINITY, f32::min);
    p.target_coverage = max_coverage(instances, &run.candidate_ids);
    let e = &config.episode;
    p.success_if_stopped = p.euclidean_to_viewpoint < e.success_distance_m
        && p.target_coverage >= e.success_min_coverage;
    p.oriented_if_stopped =
        p.success_if_stopped && p.viewpoint_yaw_error < e.oriented_success_deg.to_radians();
}

/// Largest fraction of the image covered by one of `ids`.
fn max_coverage(instances: &InstanceImage, ids: &[InstanceId]) -> f32 {
    let mut counts = [0u32; 16];
    let ids = &ids[..ids.len().min(counts.len())];
    for px in &instances.data {
        if let Some(k) = ids.iter().position(|id| id == px) {
            counts[k] += 1;
        }
    }
    let best = counts.iter().copied().max().unwrap_or(0);
    best as f32 / instances.data.len().max(1) as f32
}

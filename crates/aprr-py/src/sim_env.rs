//! One environment as Python sees it: an episode stream, the simulator, the perception of a
//! mode, the metrics at the episode's end and, when asked for, the privileged values.

use crate::episode_stream::EpisodeStream;
use crate::error::{AprrPyError, AprrPyResult};
use crate::obs_arrays::ObsSlot;
use aprr_eval::{EpisodeMetrics, perception_seed};
use aprr_perception::{Detections, PerceptionMode, Vocabulary};
use aprr_sim::{EndReason, Env, Episode, HomeLibrary, Privileged, SimConfig};
use aprr_sim_perception::{PerceptionConfig, SimFrame, SimPerception, make_perception};
use aprr_types::{Action, Pose2};
use std::sync::Arc;

/// What one step (or reset) produced besides the observation.
#[derive(Clone, Copy, Debug, Default)]
pub struct StepOutcome {
    /// The episode ended by STOP.
    pub terminated: bool,
    /// The episode ended at the step limit.
    pub truncated: bool,
    /// The metrics, at the episode's end.
    pub metrics: Option<EpisodeMetrics>,
    /// The privileged values after the step.
    pub privileged: Option<Privileged>,
    /// The episode being played (id, home).
    pub episode: (u32, u32),
    /// This outcome is a reset's (a new episode started).
    pub started: bool,
}

/// The simulator, its perception and its episode stream.
pub struct SimEnv {
    library: Arc<HomeLibrary>,
    env: Env,
    perception: Option<Box<dyn SimPerception>>,
    stream: EpisodeStream,
    detections: Detections,
    vocabulary: Option<Vocabulary>,
    episode: Option<Episode>,
    shortest_m: f32,
    path_m: f32,
    pose: Pose2,
    done: bool,
}

impl SimEnv {
    /// An environment rendering with `sim`'s camera, perceiving with `mode` (`None`: no masks);
    /// without colour (`rgb` false: no shading, the observation's `rgb` all zeros) unless its
    /// detector reads colour, which is refused.
    pub fn new(
        library: Arc<HomeLibrary>,
        sim: SimConfig,
        mode: Option<PerceptionMode>,
        stream: EpisodeStream,
        rgb: bool,
    ) -> AprrPyResult<Self> {
        let perception = mode
            .map(|m| make_perception(&PerceptionConfig::of_mode(m)))
            .transpose()?;
        if let (false, Some(p), Some(m)) = (rgb, &perception, mode)
            && p.reads_rgb()
        {
            return Err(AprrPyError::Invalid(format!(
                "rgb=False: the {} perception reads the colour frames",
                m.name()
            )));
        }
        let mut env = Env::with_config(library.clone(), sim);
        env.set_rgb(rgb);
        Ok(Self {
            env,
            library,
            perception,
            stream,
            detections: Detections::default(),
            vocabulary: None,
            episode: None,
            shortest_m: 0.0,
            path_m: 0.0,
            pose: Pose2::default(),
            done: true,
        })
    }

    /// The episode stream (to restart or seek before a reset).
    pub fn stream(&mut self) -> &mut EpisodeStream {
        &mut self.stream
    }

    /// Starts the stream's next episode and writes its first observation into `slot`.
    pub fn reset(&mut self, slot: &mut ObsSlot<'_>) -> AprrPyResult<StepOutcome> {
        let episode = self.stream.next_episode(&self.library)?;
        self.env.reset(&episode)?;
        let start = glam::Vec2::new(episode.start.x, episode.start.y);
        self.shortest_m = self
            .env
            .geometry()
            .map_or(f32::INFINITY, |g| g.field.distance_at(start));
        self.path_m = 0.0;
        self.pose = episode.start;
        self.vocabulary = Some(Vocabulary::for_goal(episode.goal));
        if let Some(p) = self.perception.as_mut() {
            p.reset(perception_seed(&episode));
        }
        self.episode = Some(episode);
        self.done = false;
        self.observe(slot)?;
        Ok(StepOutcome {
            privileged: self.env.privileged(),
            episode: (episode.id.0, episode.home.0),
            started: true,
            ..StepOutcome::default()
        })
    }

    /// Whether the episode has ended (or none has started): the next call must be a reset.
    pub fn needs_reset(&self) -> bool {
        self.done
    }

    /// Takes `action` and writes the next observation into `slot`.
    pub fn step(&mut self, action: Action, slot: &mut ObsSlot<'_>) -> AprrPyResult<StepOutcome> {
        let episode = self
            .episode
            .ok_or_else(|| AprrPyError::Invalid("step() before reset()".into()))?;
        if self.done {
            return Err(AprrPyError::Invalid(
                "step() after the episode's end: call reset() first".into(),
            ));
        }
        let p = self.env.step(action)?.privileged;
        self.path_m += self.pose.distance(&p.pose);
        self.pose = p.pose;
        self.done = p.end.is_some();
        self.observe(slot)?;
        let metrics = self.done.then(|| {
            EpisodeMetrics::from_final(&p, self.shortest_m, self.path_m, &self.env.config().episode)
        });
        Ok(StepOutcome {
            terminated: p.end == Some(EndReason::Stop),
            truncated: p.end == Some(EndReason::MaxSteps),
            metrics,
            privileged: Some(p),
            episode: (episode.id.0, episode.home.0),
            started: false,
        })
    }

    /// Runs perception on the current frame and writes the observation into `slot`.
    fn observe(&mut self, slot: &mut ObsSlot<'_>) -> AprrPyResult<()> {
        let vocabulary = self.vocabulary.as_ref().expect("set at reset");
        if let Some(p) = self.perception.as_mut() {
            let frame = SimFrame::of(&self.env).expect("reset sets an observation");
            p.detect(&frame, vocabulary, &mut self.detections)?;
        }
        let obs = self.env.observation().expect("reset sets an observation");
        slot.write(obs, &self.detections, vocabulary);
        Ok(())
    }
}

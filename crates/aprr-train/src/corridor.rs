//! A tiny corridor task for learning tests: the agent starts at cell 0 of a corridor of `length`
//! cells facing its end and must walk to the last cell and STOP there. Forward moves one cell,
//! turns waste a step, STOP ends the episode (success only at the end). The observation is the
//! policy's usual input: the depth channel shows the wall ahead at the remaining distance, the
//! pose input the position. Reward: +1 per cell of progress, +10 on success, -0.005 per step.

use crate::error::{TrainError, TrainResult};
use crate::label_source::LabelSource;
use crate::vec_env::{EnvTimings, EpisodeStats, StepInfo, VecEnv};
use aprr_policy::{NetConfig, ObsBatch};
use aprr_types::Action;

/// `n` corridors.
#[derive(Clone, Debug)]
pub struct CorridorEnvs {
    length: usize,
    max_steps: u32,
    pos: Vec<usize>,
    steps: Vec<u32>,
    returns: Vec<f32>,
    prev: Vec<Option<Action>>,
}

impl CorridorEnvs {
    /// `n` corridors of `length` cells, episodes cut at `max_steps`.
    pub fn new(n: usize, length: usize, max_steps: u32) -> Self {
        Self {
            length,
            max_steps,
            pos: vec![0; n],
            steps: vec![0; n],
            returns: vec![0.0; n],
            prev: vec![None; n],
        }
    }

    fn reset(&mut self, i: usize) {
        self.pos[i] = 0;
        self.steps[i] = 0;
        self.returns[i] = 0.0;
        self.prev[i] = None;
    }
}

impl VecEnv for CorridorEnvs {
    fn num_envs(&self) -> usize {
        self.pos.len()
    }

    fn observe(&mut self, config: &NetConfig, obs: &mut ObsBatch) -> TrainResult<()> {
        let plane = config.image_height * config.image_width;
        for (i, slot) in obs.slots_mut(config).into_iter().enumerate() {
            let remaining = (self.length - 1 - self.pos[i]) as f32 / self.length as f32;
            slot.image.fill(0.0);
            slot.image[..plane].fill(remaining);
            slot.pose[..4].copy_from_slice(&[
                self.pos[i] as f32 / self.length as f32,
                0.0,
                0.0,
                1.0,
            ]);
            *slot.ids[0] = 0;
            *slot.ids[1] = 0;
            *slot.ids[2] = self.prev[i].map_or(4, |a| a.index() as i64);
        }
        Ok(())
    }

    fn step(&mut self, actions: &[Action], out: &mut [StepInfo]) -> TrainResult<()> {
        for (i, (&a, info)) in actions.iter().zip(out.iter_mut()).enumerate() {
            let goal = self.length - 1;
            let mut reward = -0.005;
            let mut success = false;
            let mut done = false;
            match a {
                Action::MoveForward if self.pos[i] < goal => {
                    self.pos[i] += 1;
                    reward += 1.0;
                }
                Action::Stop => {
                    done = true;
                    success = self.pos[i] == goal;
                    if success {
                        reward += 10.0;
                    }
                }
                _ => {}
            }
            self.steps[i] += 1;
            self.returns[i] += reward;
            self.prev[i] = Some(a);
            done |= self.steps[i] >= self.max_steps;
            *info = StepInfo {
                reward,
                done,
                episode: done.then_some(EpisodeStats {
                    episode_return: self.returns[i],
                    success,
                    steps: self.steps[i],
                }),
            };
            if done {
                self.reset(i);
            }
        }
        Ok(())
    }

    fn snapshot(&self) -> serde_json::Value {
        serde_json::json!({
            "pos": self.pos,
            "steps": self.steps,
            "returns": self.returns,
            "prev": self.prev.iter().map(|a| a.map(|a| a.index())).collect::<Vec<_>>(),
        })
    }

    fn restore(&mut self, s: &serde_json::Value) -> TrainResult<()> {
        let bad = |m: &str| TrainError::Config {
            field: "corridor snapshot".into(),
            message: m.into(),
        };
        let get = |k: &str| s.get(k).ok_or_else(|| bad(k));
        self.pos = serde_json::from_value(get("pos")?.clone()).map_err(|e| bad(&e.to_string()))?;
        self.steps =
            serde_json::from_value(get("steps")?.clone()).map_err(|e| bad(&e.to_string()))?;
        self.returns =
            serde_json::from_value(get("returns")?.clone()).map_err(|e| bad(&e.to_string()))?;
        let prev: Vec<Option<usize>> =
            serde_json::from_value(get("prev")?.clone()).map_err(|e| bad(&e.to_string()))?;
        self.prev = prev
            .into_iter()
            .map(|p| p.and_then(Action::from_index))
            .collect();
        Ok(())
    }

    fn timings(&self) -> EnvTimings {
        EnvTimings::default()
    }
}

impl LabelSource for CorridorEnvs {
    /// The expert walks to the end and stops.
    fn expert_actions(&self, out: &mut [Action]) -> bool {
        for (a, &p) in out.iter_mut().zip(&self.pos) {
            *a = if p + 1 == self.length {
                Action::Stop
            } else {
                Action::MoveForward
            };
        }
        true
    }

    /// A STOP succeeds at the last cell.
    fn stop_successes(&self, out: &mut [bool]) -> bool {
        for (s, &p) in out.iter_mut().zip(&self.pos) {
            *s = p + 1 == self.length;
        }
        true
    }
}

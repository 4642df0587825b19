//! PPO, read top to bottom like CleanRL's `ppo_atari_lstm.py`: collect a rollout with the current
//! policy, compute GAE advantages, then `epochs` passes of minibatches of whole environment
//! sequences (the LSTM re-run from the rollout's initial state, zeroed at episode starts), each a
//! clipped-surrogate + value + entropy loss, global-norm clipping and an Adam step.

use crate::error::TrainResult;
use crate::gae::compute_gae;
use crate::grad_clip::clip_global_norm;
use crate::ppo_loss::{
    LossCoefficients, LossTargets, bc_loss, normalize_advantages, ppo_loss, stop_head_loss,
    value_regression,
};
use crate::rollout::{Rollout, explained_variance, gather};
use crate::train_config::TrainConfig;
use crate::vec_env::{EpisodeStats, StepInfo, VecEnv};
use aprr_policy::ActionSelection;
use aprr_policy::burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use aprr_policy::burn::prelude::*;
use aprr_policy::{
    ActorCritic, LstmState, ObsBatch, Policy, PolicyState, choose, float_tensor, int_tensor,
};
use aprr_types::Action;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::time::Instant;

/// Episodes averaged in the success and return statistics (habitat-baselines' window).
pub const STATS_WINDOW: usize = 100;

/// Diagnostics of one update (one line of `metrics.jsonl`).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct UpdateMetrics {
    /// Updates done, this one included.
    pub update: u64,
    /// `bc` (behaviour cloning from the expert), `stop-head` (the STOP head alone) or `ppo`.
    pub phase: String,
    /// Behaviour cloning: cross-entropy to the expert's actions (0 in PPO).
    pub bc_loss: f32,
    /// Behaviour cloning: fraction of steps where the policy's most probable action is the
    /// expert's (0 in PPO).
    pub bc_accuracy: f32,
    /// Environment steps so far.
    pub env_steps: u64,
    /// Wall time of the run so far (s), across resumes.
    pub wall_s: f64,
    /// Environment steps per second of this update, end to end.
    pub steps_per_s: f64,
    /// Episodes finished so far.
    pub episodes: u64,
    /// Mean return of the last (up to) 100 episodes.
    pub mean_return: f32,
    /// Success rate of the last (up to) 100 episodes.
    pub success_rate: f32,
    /// Mean length of the last (up to) 100 episodes.
    pub mean_episode_steps: f32,
    /// Clipped surrogate loss (mean over minibatches).
    pub policy_loss: f32,
    /// Value loss.
    pub value_loss: f32,
    /// Policy entropy (nats).
    pub entropy: f32,
    /// Approximate KL between the rollout and the updated policy.
    pub approx_kl: f32,
    /// Fraction of clipped ratios.
    pub clipfrac: f32,
    /// Explained variance of the returns by the rollout's values (NaN, written `null`, when
    /// the returns are constant).
    #[serde(deserialize_with = "f32_or_nan")]
    pub explained_variance: f32,
    /// Global gradient norm before clipping (mean over minibatches).
    pub grad_norm: f32,
    /// This update's seconds in simulation (CPU seconds summed over environments).
    pub sim_s: f64,
    /// This update's seconds in perception, mapping and encoding (CPU seconds summed).
    pub perception_s: f64,
    /// This update's wall seconds stepping the environments (sim + perception, in parallel).
    pub env_wall_s: f64,
    /// This update's wall seconds of policy inference during the rollout.
    pub inference_s: f64,
    /// This update's wall seconds of learning (GAE + PPO epochs).
    pub learning_s: f64,
    /// STOP-head training: the weighted binary cross-entropy (0 in the other phases).
    #[serde(default)]
    pub stop_loss: f32,
    /// STOP-head training: share of the rollout's steps where a STOP would succeed.
    #[serde(default)]
    pub stop_positives: f32,
    /// STOP-head training: of the rollout's steps where the head (before this update, so on
    /// steps it has not learnt from) gave a success probability >= 0.5, the share where a STOP
    /// would succeed (NaN, written `null`, when none).
    #[serde(default, deserialize_with = "f32_or_nan")]
    pub stop_precision: f32,
    /// STOP-head training: of the steps where a STOP would succeed, the share where the head
    /// gave >= 0.5 (NaN, written `null`, when none).
    #[serde(default, deserialize_with = "f32_or_nan")]
    pub stop_recall: f32,
}

/// A float of `metrics.jsonl`, where serde_json writes NaN as `null`.
fn f32_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    Ok(Option::<f32>::deserialize(d)?.unwrap_or(f32::NAN))
}

/// What an update trains.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Behaviour cloning (DAgger) from the expert.
    Bc,
    /// The STOP head alone, on the simulator's success check.
    StopHead,
    /// PPO.
    Ppo,
}

/// The trainer's state besides the network and optimizer (saved in checkpoints).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainerState {
    /// Updates done.
    pub updates: u64,
    /// Environment steps done.
    pub env_steps: u64,
    /// Episodes finished.
    pub episodes: u64,
    /// Wall seconds so far.
    pub wall_s: f64,
    /// The sampling / shuffling stream: seed, stream and word position.
    pub rng: ([u8; 32], u64, String),
    /// LSTM hidden state of the environments `[N * hidden]`.
    pub h: Vec<f32>,
    /// LSTM cell state `[N * hidden]`.
    pub c: Vec<f32>,
    /// Per environment, 0 when its current observation starts an episode.
    pub keep: Vec<f32>,
    /// The last episodes' (return, success, steps).
    pub window: Vec<(f32, bool, u32)>,
}

/// PPO on a [`VecEnv`].
pub struct Trainer<E: VecEnv> {
    config: TrainConfig,
    envs: E,
    device: Device,
    model: ActorCritic,
    optimizer: ModuleOptimizer,
    rng: ChaCha8Rng,
    state: PolicyState,
    keep: Vec<f32>,
    updates: u64,
    env_steps: u64,
    episodes: u64,
    wall_s: f64,
    window: VecDeque<EpisodeStats>,
    rollout: Rollout,
    obs: ObsBatch,
    infos: Vec<StepInfo>,
}

impl<E: VecEnv> Trainer<E> {
    /// A fresh run: weights from `config.seed`.
    pub fn new(config: TrainConfig, envs: E) -> TrainResult<Self> {
        config.validate()?;
        let device = Device::flex().autodiff();
        let model = ActorCritic::seeded(&config.net, &device, config.seed);
        let optimizer = AdamConfig::new().with_epsilon(config.adam_eps).init();
        let n = envs.num_envs();
        let inference = Device::flex();
        let init = config.init_weights.clone();
        let mut trainer = Self {
            rng: ChaCha8Rng::seed_from_u64(config.seed ^ 0x7070_0000),
            state: PolicyState::zeros(n, config.net.hidden, &inference),
            keep: vec![0.0; n],
            obs: ObsBatch::zeros(&config.net, n),
            infos: vec![StepInfo::default(); n],
            config,
            envs,
            device,
            model,
            optimizer,
            updates: 0,
            env_steps: 0,
            episodes: 0,
            wall_s: 0.0,
            window: VecDeque::new(),
            rollout: Rollout::default(),
        };
        if !init.is_empty() {
            trainer.load_weights(std::path::Path::new(&init))?;
        }
        Ok(trainer)
    }

    /// Starts from the weights of the checkpoint at `path` (its network config must be this
    /// run's, but for a STOP head this run adds), keeping the fresh optimizer and counters.
    pub fn load_weights(&mut self, path: &std::path::Path) -> TrainResult<()> {
        aprr_policy::load_trunk_weights(path, &mut self.model, &self.config.net)?;
        Ok(())
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The network being trained.
    pub fn model(&self) -> &ActorCritic {
        &self.model
    }

    /// The environments.
    pub fn envs(&self) -> &E {
        &self.envs
    }

    /// Updates done.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Environment steps done.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }

    /// Whether the budget of environment steps is spent.
    pub fn finished(&self) -> bool {
        self.env_steps >= self.config.total_env_steps
    }

    /// One PPO iteration: rollout, GAE, update. Returns its diagnostics.
    pub fn update(&mut self) -> TrainResult<UpdateMetrics> {
        let t0 = Instant::now();
        let env_before = self.envs.timings();
        let phase = self.phase();
        let bc = phase == Phase::Bc;
        if !bc {
            self.envs.release_expert();
        }
        // One inference copy of the network serves the rollout and its bootstrap value.
        let policy = Policy::new(&self.model, self.config.net.clone());
        let (inference_s, env_wall_s) = self.collect_rollout(&policy, phase)?;
        let t_learn = Instant::now();
        let (advantages, returns) = self.advantages(&policy)?;
        let losses = match phase {
            Phase::Bc => self.bc_epochs(&returns),
            Phase::StopHead => self.stop_head_epochs(),
            Phase::Ppo => self.ppo_epochs(&advantages, &returns),
        };
        let stop = phase == Phase::StopHead;
        let [stop_positives, stop_precision, stop_recall] = self.stop_head_scores();
        let learning_s = t_learn.elapsed().as_secs_f64();
        self.updates += 1;
        self.env_steps += self.config.batch_steps();
        let elapsed = t0.elapsed().as_secs_f64();
        self.wall_s += elapsed;
        let env_after = self.envs.timings();
        let w = self.window.len().max(1) as f32;
        Ok(UpdateMetrics {
            update: self.updates,
            phase: match phase {
                Phase::Bc => "bc",
                Phase::StopHead => "stop-head",
                Phase::Ppo => "ppo",
            }
            .into(),
            bc_loss: if bc { losses[0] } else { 0.0 },
            bc_accuracy: if bc { losses[4] } else { 0.0 },
            env_steps: self.env_steps,
            wall_s: self.wall_s,
            steps_per_s: self.config.batch_steps() as f64 / elapsed,
            episodes: self.episodes,
            mean_return: self.window.iter().map(|e| e.episode_return).sum::<f32>() / w,
            success_rate: self.window.iter().filter(|e| e.success).count() as f32 / w,
            mean_episode_steps: self.window.iter().map(|e| e.steps as f32).sum::<f32>() / w,
            policy_loss: if phase == Phase::Ppo { losses[0] } else { 0.0 },
            value_loss: losses[1],
            entropy: losses[2],
            approx_kl: losses[3],
            clipfrac: if phase == Phase::Ppo { losses[4] } else { 0.0 },
            grad_norm: losses[5],
            explained_variance: explained_variance(&self.rollout.values, &returns),
            sim_s: env_after.sim_s - env_before.sim_s,
            perception_s: env_after.perception_s - env_before.perception_s,
            env_wall_s,
            inference_s,
            learning_s,
            stop_loss: if stop { losses[0] } else { 0.0 },
            stop_positives,
            stop_precision,
            stop_recall,
        })
    }

    /// The share of executed actions that are the expert's in this update's behaviour cloning:
    /// 1 at the start, falling linearly to `bc_expert_share_end` at `bc_env_steps`.
    fn expert_share(&self) -> f32 {
        let c = &self.config;
        let progress = self.env_steps as f32 / c.bc_env_steps.max(1) as f32;
        1.0 - (1.0 - c.bc_expert_share_end) * progress.min(1.0)
    }

    /// What this update trains: the STOP head for the first `stop_head_env_steps`, then the
    /// expert's cloning for the first `bc_env_steps` (the two never share a run), then PPO.
    fn phase(&self) -> Phase {
        if self.env_steps < self.config.stop_head_env_steps {
            Phase::StopHead
        } else if self.env_steps < self.config.bc_env_steps {
            Phase::Bc
        } else {
            Phase::Ppo
        }
    }

    /// Steps the environments `rollout_steps` times with actions sampled from the current
    /// policy (the expert's in cloning, never STOP in STOP-head training), storing everything
    /// the phase learns from. Returns (inference, environment) wall seconds.
    fn collect_rollout(&mut self, policy: &Policy, phase: Phase) -> TrainResult<(f64, f64)> {
        let bc = phase == Phase::Bc;
        let selection = match phase {
            Phase::StopHead => ActionSelection::NeverStop,
            Phase::Bc | Phase::Ppo => ActionSelection::Sample,
        };
        let (t, n) = (self.config.rollout_steps, self.envs.num_envs());
        let (h0, c0) = self.state.to_vecs();
        self.rollout.start(t, n, h0, c0);
        let (mut inference_s, mut env_s) = (0.0, 0.0);
        let mut actions = vec![Action::Stop; n];
        let mut labels = vec![Action::Stop; n];
        let mut successes = vec![false; n];
        let expert_share = self.expert_share();
        for _ in 0..t {
            let t_env = Instant::now();
            self.envs.observe(&self.config.net, &mut self.obs)?;
            env_s += t_env.elapsed().as_secs_f64();
            let t_inf = Instant::now();
            let out = policy.step(&self.obs, &mut self.state, &self.keep)?;
            inference_s += t_inf.elapsed().as_secs_f64();
            self.rollout.obs.extend(&self.obs);
            self.rollout.keep.extend_from_slice(&self.keep);
            if bc && !self.envs.expert_actions(&mut labels) {
                return Err(crate::TrainError::Config {
                    field: "bc_env_steps".into(),
                    message: "behaviour cloning needs environments with an expert".into(),
                });
            }
            if phase == Phase::StopHead {
                self.record_stop_labels(&out.stop, &mut successes)?;
            }
            for (i, a) in actions.iter_mut().enumerate() {
                let p: [f32; 4] = out.probs[4 * i..4 * i + 4].try_into().expect("4 actions");
                let sampled = choose(&p, selection, &mut self.rng);
                // Behaviour cloning stores the expert's label; the executed action is the
                // expert's with probability `expert_share`, else the policy's sample.
                *a = if bc && self.rng.random::<f32>() < expert_share {
                    labels[i]
                } else {
                    sampled
                };
                let stored = if bc { labels[i] } else { *a };
                self.rollout.actions.push(stored.index() as i64);
                self.rollout.logp.push(p[stored.index()].max(1e-12).ln());
            }
            self.rollout.values.extend_from_slice(&out.values);
            let t_env = Instant::now();
            self.envs.step(&actions, &mut self.infos)?;
            env_s += t_env.elapsed().as_secs_f64();
            self.record_step();
        }
        Ok((inference_s, env_s))
    }

    /// Stores the STOP head's probabilities `probs [N]` and the simulator's success check of
    /// the current observations (STOP-head training).
    fn record_stop_labels(&mut self, probs: &[f32], successes: &mut [bool]) -> TrainResult<()> {
        if !self.envs.stop_successes(successes) {
            return Err(crate::TrainError::Config {
                field: "stop_head_env_steps".into(),
                message: "STOP-head training needs a task that can tell where a STOP succeeds"
                    .into(),
            });
        }
        let r = &mut self.rollout;
        r.stop_success
            .extend(successes.iter().map(|&s| if s { 1.0 } else { 0.0 }));
        r.stop_prob.extend_from_slice(probs);
        Ok(())
    }

    /// Stores one step's rewards and episode ends; episode ends zero the next state.
    fn record_step(&mut self) {
        for (i, info) in self.infos.iter().enumerate() {
            self.rollout.rewards.push(info.reward);
            self.rollout.dones.push(if info.done { 1.0 } else { 0.0 });
            self.keep[i] = if info.done { 0.0 } else { 1.0 };
            if let Some(e) = info.episode {
                self.episodes += 1;
                self.window.push_back(e);
                if self.window.len() > STATS_WINDOW {
                    self.window.pop_front();
                }
            }
        }
    }

    /// GAE over the rollout, bootstrapped from the value of the observation after it.
    fn advantages(&mut self, policy: &Policy) -> TrainResult<(Vec<f32>, Vec<f32>)> {
        self.envs.observe(&self.config.net, &mut self.obs)?;
        let mut state = self.state.clone();
        let last = policy.step(&self.obs, &mut state, &self.keep)?;
        let r = &self.rollout;
        Ok(compute_gae(
            &r.rewards,
            &r.values,
            &r.dones,
            &last.values,
            self.config.gamma,
            self.config.gae_lambda,
        ))
    }

    /// `epochs` passes over minibatches of whole environments. Returns the means of
    /// [policy loss, value loss, entropy, approx_kl, clipfrac, grad norm].
    fn ppo_epochs(&mut self, advantages: &[f32], returns: &[f32]) -> [f32; 6] {
        let c = &self.config;
        let coefficients = LossCoefficients {
            clip: c.clip,
            value: c.value_coef,
            entropy: c.entropy_coef,
            clip_value: c.clip_value_loss,
        };
        self.epochs(|t, envs| t.minibatch(envs, advantages, returns, &coefficients))
    }

    /// Behaviour-cloning passes, with PPO's epochs and minibatches: weighted cross-entropy to the
    /// expert's labels, plus (when `bc_value_coef` > 0) the critic head's regression on
    /// `returns` from the detached hidden state, so the value loss shapes only the critic head
    /// and never the trunk the actor imitates with. Returns the means of
    /// [cross-entropy, value loss, 0, 0, accuracy, grad norm].
    fn bc_epochs(&mut self, returns: &[f32]) -> [f32; 6] {
        let weights = self.bc_weights();
        let value_coef = self.config.bc_value_coef;
        self.epochs(|t, envs| {
            let (hidden, index) = t.hidden_sequences(envs);
            let logits = t.model.heads(hidden.clone()).logits;
            let actions = gather(&t.rollout.actions, &index);
            let (ce_loss, ce, acc) = bc_loss(logits, &actions, &gather(&weights, &index));
            let (total, value) = if value_coef > 0.0 {
                let values = t.model.heads(hidden.detach()).values;
                let v = value_regression(values, &gather(returns, &index));
                let value = v.clone().into_scalar::<f32>();
                (ce_loss + v * value_coef, value)
            } else {
                (ce_loss, 0.0)
            };
            let norm = t.gradient_step(total);
            [ce, value, 0.0, 0.0, acc, norm]
        })
    }

    /// STOP-head passes, with PPO's epochs and minibatches: the weighted binary cross-entropy of
    /// the head on the trunk's (detached) features and hidden states against the simulator's
    /// success check. Returns the means of [cross-entropy, 0, 0, 0, 0, grad norm].
    fn stop_head_epochs(&mut self) -> [f32; 6] {
        let w = self.config.stop_head_positive_weight;
        let weights: Vec<f32> = self
            .rollout
            .stop_success
            .iter()
            .map(|&y| if y > 0.5 { w } else { 1.0 })
            .collect();
        // The frozen trunk runs once per rollout, without autodiff (its graph would never be
        // consumed); row k of its outputs is rollout sample k (all environments, time-major).
        let inference = Device::flex();
        let frozen = self.model.valid().to_device(&inference);
        let all: Vec<usize> = (0..self.rollout.envs).collect();
        let (_, features, hidden, _) = self.sequences_of(&frozen, &inference, &all);
        let to_learner = |x: Tensor<2>| Tensor::<2>::from_data(x.into_data(), &self.device);
        let (features, hidden) = (to_learner(features), to_learner(hidden));
        self.epochs(|t, envs| {
            let net = &t.config.net;
            let (obs, index) = t.rollout.subset(net, envs);
            let k: Vec<i64> = index.iter().map(|&k| k as i64).collect();
            let rows = int_tensor(&k, [k.len()], &t.device);
            let (f, h) = (
                features.clone().select(0, rows.clone()),
                hidden.clone().select(0, rows),
            );
            let Some(logits) = t.model.stop_logits(net, &obs, f, h, &t.device) else {
                return [0.0; 6];
            };
            let labels = gather(&t.rollout.stop_success, &index);
            let (loss, value) = stop_head_loss(logits, &labels, &gather(&weights, &index));
            let norm = t.gradient_step(loss);
            [value, 0.0, 0.0, 0.0, 0.0, norm]
        })
    }

    /// The rollout's [share of steps where a STOP would succeed, precision, recall] of the STOP
    /// head's probabilities at 0.5 (zeros outside STOP-head training; NaN for an empty ratio).
    fn stop_head_scores(&self) -> [f32; 3] {
        let r = &self.rollout;
        if r.stop_success.is_empty() {
            return [0.0; 3];
        }
        let pairs = || r.stop_success.iter().zip(&r.stop_prob);
        let count = |f: &dyn Fn(bool, bool) -> bool| {
            pairs().filter(|&(&y, &p)| f(y > 0.5, p >= 0.5)).count() as f32
        };
        let positives = count(&|y, _| y);
        let predicted = count(&|_, p| p);
        let hits = count(&|y, p| y && p);
        [
            positives / r.stop_success.len() as f32,
            hits / predicted,
            hits / positives,
        ]
    }

    /// Per rollout sample, its behaviour-cloning weight: `bc_visible_weight` where the image's
    /// target-object channel is not empty, times `bc_stop_weight` where the label is STOP.
    fn bc_weights(&self) -> Vec<f32> {
        let c = &self.config;
        let plane = c.net.image_height * c.net.image_width;
        let image_len = c.net.image_len();
        let stop = Action::Stop.index() as i64;
        (0..self.rollout.actions.len())
            .map(|k| {
                let object =
                    &self.rollout.obs.image[k * image_len + plane..k * image_len + 2 * plane];
                let visible = object.iter().any(|&v| v > 0.0);
                let w = if visible { c.bc_visible_weight } else { 1.0 };
                w * if self.rollout.actions[k] == stop {
                    c.bc_stop_weight
                } else {
                    1.0
                }
            })
            .collect()
    }

    /// Runs `step` on each minibatch of environments (`minibatches` per epoch, reshuffled every
    /// epoch) and returns the means of its six statistics.
    fn epochs(&mut self, mut step: impl FnMut(&mut Self, &[usize]) -> [f32; 6]) -> [f32; 6] {
        let n = self.rollout.envs;
        let per = n / self.config.minibatches;
        let mut order: Vec<usize> = (0..n).collect();
        let mut sums = [0.0f32; 6];
        let mut count = 0.0f32;
        for _ in 0..self.config.epochs {
            order.shuffle(&mut self.rng);
            for envs in order.clone().chunks(per) {
                let stats = step(self, envs);
                sums.iter_mut().zip(stats).for_each(|(s, v)| *s += v);
                count += 1.0;
            }
        }
        sums.map(|s| s / count)
    }

    /// The network re-run over the whole rollout of `envs` from the rollout's initial state.
    /// Returns the outputs and the rollout indices they correspond to (time-major over `envs`).
    fn forward_sequences(&self, envs: &[usize]) -> (aprr_policy::ActorCriticOutput, Vec<usize>) {
        let (hidden, index) = self.hidden_sequences(envs);
        (self.model.heads(hidden), index)
    }

    /// The LSTM's hidden states `[T * |envs|, hidden]` over the rollout of `envs` (time-major),
    /// from the rollout's initial state, and the rollout indices they correspond to.
    fn hidden_sequences(&self, envs: &[usize]) -> (Tensor<2>, Vec<usize>) {
        let (_, _, hidden, index) = self.sequences_of(&self.model, &self.device, envs);
        (hidden, index)
    }

    /// The observations of `envs`, the features `model` (on `device`) reads from them and its
    /// LSTM's hidden states over the rollout (time-major), and their rollout indices.
    fn sequences_of(
        &self,
        model: &ActorCritic,
        device: &Device,
        envs: &[usize],
    ) -> (ObsBatch, Tensor<2>, Tensor<2>, Vec<usize>) {
        let net = &self.config.net;
        let (obs, index) = self.rollout.subset(net, envs);
        let rows = |v: &[f32]| -> Vec<f32> {
            envs.iter()
                .flat_map(|&e| v[e * net.hidden..(e + 1) * net.hidden].iter().copied())
                .collect()
        };
        let m = envs.len();
        let state = LstmState {
            h: float_tensor(&rows(&self.rollout.h0), [m, net.hidden], device),
            c: float_tensor(&rows(&self.rollout.c0), [m, net.hidden], device),
        };
        let keep = gather(&self.rollout.keep, &index);
        let (features, hidden) =
            model.sequence_features_hidden(net, &obs, state, &keep, self.rollout.steps, device);
        (obs, features, hidden, index)
    }

    /// Back-propagates `loss`, clips the global norm, takes an Adam step. Returns the norm.
    fn gradient_step(&mut self, loss: Tensor<1>) -> f32 {
        let mut grads = GradientsParams::from_grads(loss.backward(), &self.model);
        let norm = clip_global_norm(&self.model, &mut grads, self.config.max_grad_norm);
        self.model = self
            .optimizer
            .step(self.config.lr, self.model.clone(), grads);
        norm
    }

    /// One gradient step on the sequences of `envs`.
    fn minibatch(
        &mut self,
        envs: &[usize],
        advantages: &[f32],
        returns: &[f32],
        coefficients: &LossCoefficients,
    ) -> [f32; 6] {
        let (out, index) = self.forward_sequences(envs);
        let mut adv = gather(advantages, &index);
        if self.config.normalize_advantages {
            normalize_advantages(&mut adv);
        }
        let (actions, old_logp) = (
            gather(&self.rollout.actions, &index),
            gather(&self.rollout.logp, &index),
        );
        let (old_values, returns) = (
            gather(&self.rollout.values, &index),
            gather(returns, &index),
        );
        let targets = LossTargets {
            actions: &actions,
            old_logp: &old_logp,
            old_values: &old_values,
            advantages: &adv,
            returns: &returns,
        };
        let loss = ppo_loss(out.logits, out.values, &targets, coefficients);
        let norm = self.gradient_step(loss.total.clone());
        [
            loss.policy,
            loss.value,
            loss.entropy,
            loss.approx_kl,
            loss.clipfrac,
            norm,
        ]
    }
}

/// Access for checkpointing (in `train_checkpoint.rs`).
impl<E: VecEnv> Trainer<E> {
    pub(crate) fn parts(&self) -> (&ActorCritic, &ModuleOptimizer, TrainerState, &E) {
        let (h, c) = self.state.to_vecs();
        let state = TrainerState {
            updates: self.updates,
            env_steps: self.env_steps,
            episodes: self.episodes,
            wall_s: self.wall_s,
            rng: (
                self.rng.get_seed(),
                self.rng.get_stream(),
                self.rng.get_word_pos().to_string(),
            ),
            h,
            c,
            keep: self.keep.clone(),
            window: self
                .window
                .iter()
                .map(|e| (e.episode_return, e.success, e.steps))
                .collect(),
        };
        (&self.model, &self.optimizer, state, &self.envs)
    }

    pub(crate) fn restore_parts(
        &mut self,
        model: ActorCritic,
        optimizer: ModuleOptimizer,
        state: TrainerState,
        word_pos: u128,
    ) {
        self.model = model;
        self.optimizer = optimizer;
        self.updates = state.updates;
        self.env_steps = state.env_steps;
        self.episodes = state.episodes;
        self.wall_s = state.wall_s;
        let (seed, stream, _) = state.rng;
        self.rng = ChaCha8Rng::from_seed(seed);
        self.rng.set_stream(stream);
        self.rng.set_word_pos(word_pos);
        let hidden = self.config.net.hidden;
        self.state = PolicyState::from_vecs(&state.h, &state.c, hidden, &Device::flex());
        self.keep = state.keep;
        self.window = state
            .window
            .into_iter()
            .map(|(episode_return, success, steps)| EpisodeStats {
                episode_return,
                success,
                steps,
            })
            .collect();
    }

    pub(crate) fn envs_mut(&mut self) -> &mut E {
        &mut self.envs
    }

    pub(crate) fn device(&self) -> &Device {
        &self.device
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_with_missing_scores_read_back() {
        let m = UpdateMetrics {
            update: 3,
            explained_variance: f32::NAN,
            stop_precision: f32::NAN,
            stop_recall: 0.5,
            ..UpdateMetrics::default()
        };
        let line = serde_json::to_string(&m).unwrap();
        assert!(line.contains("\"stop_precision\":null"), "{line}");
        let back: UpdateMetrics = serde_json::from_str(&line).unwrap();
        assert!(back.explained_variance.is_nan() && back.stop_precision.is_nan());
        assert_eq!((back.update, back.stop_recall), (3, 0.5));
    }
}

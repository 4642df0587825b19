//! The trainer: the network, Adam, the sampling stream, the counters and one rollout's storage,
//! and the loop every phase shares: collect a rollout with the current policy, compute GAE
//! advantages over it, then let the update's [`TrainingPhase`] learn from it (`ppo.rs`,
//! `imitation.rs`, `stop_head_training.rs`) with `epochs` passes of minibatches of whole
//! environment sequences, each a gradient step with global-norm clipping.

use crate::critic_warmup::CriticWarmup;
use crate::error::TrainResult;
use crate::gae::compute_gae;
use crate::grad_clip::clip_global_norm;
use crate::imitation::Imitation;
use crate::ppo::Ppo;
use crate::ppo_loss::value_regression;
use crate::rollout::{Rollout, explained_variance, gather};
use crate::stop_head_training::StopHeadTraining;
use crate::train_config::TrainConfig;
use crate::training_phase::TrainingPhase;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::{EpisodeStats, StepInfo, VecEnv};
use aprr_policy::burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use aprr_policy::burn::prelude::*;
use aprr_policy::{ActorCritic, LstmState, ObsBatch, Policy, PolicyState, choose, float_tensor};
use aprr_types::Action;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::time::Instant;

/// Episodes averaged in the success and return statistics (habitat-baselines' window).
pub const STATS_WINDOW: usize = 100;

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
    /// Stage 2 with a held driver: per environment whether the Category Net drives its current
    /// stretch (left out when empty, so other runs' files are as they were).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rl_drives: Vec<bool>,
}

impl TrainerState {
    /// The state of a run with `[updates, env_steps, episodes]`, `wall_s`, its sampling stream,
    /// its LSTM states, keeps and episode window.
    pub(crate) fn capture(
        [updates, env_steps, episodes]: [u64; 3],
        wall_s: f64,
        rng: &ChaCha8Rng,
        state: &PolicyState,
        keep: &[f32],
        window: &VecDeque<EpisodeStats>,
    ) -> Self {
        let (h, c) = state.to_vecs();
        Self {
            updates,
            env_steps,
            episodes,
            wall_s,
            rng: (
                rng.get_seed(),
                rng.get_stream(),
                rng.get_word_pos().to_string(),
            ),
            h,
            c,
            keep: keep.to_vec(),
            window: window
                .iter()
                .map(|e| (e.episode_return, e.success, e.steps))
                .collect(),
            rl_drives: Vec::new(),
        }
    }

    /// The sampling stream, at `word_pos` (parsed from `rng.2` by the loader).
    pub(crate) fn rng_at(&self, word_pos: u128) -> ChaCha8Rng {
        let (seed, stream, _) = self.rng;
        let mut rng = ChaCha8Rng::from_seed(seed);
        rng.set_stream(stream);
        rng.set_word_pos(word_pos);
        rng
    }

    /// The LSTM states, of width `hidden`.
    pub(crate) fn policy_state(&self, hidden: usize) -> PolicyState {
        PolicyState::from_vecs(&self.h, &self.c, hidden, &Device::flex())
    }

    /// The window of the last episodes' statistics.
    pub(crate) fn episode_window(&self) -> VecDeque<EpisodeStats> {
        self.window
            .iter()
            .map(|&(episode_return, success, steps)| EpisodeStats {
                episode_return,
                success,
                steps,
            })
            .collect()
    }
}

/// Training on a [`VecEnv`]: the phases of `config` in turn (see [`Trainer::phase`]).
pub struct Trainer<E: VecEnv> {
    pub(crate) config: TrainConfig,
    pub(crate) envs: E,
    pub(crate) device: Device,
    pub(crate) model: ActorCritic,
    optimizer: ModuleOptimizer,
    pub(crate) rng: ChaCha8Rng,
    state: PolicyState,
    keep: Vec<f32>,
    updates: u64,
    pub(crate) env_steps: u64,
    episodes: u64,
    wall_s: f64,
    window: VecDeque<EpisodeStats>,
    pub(crate) rollout: Rollout,
    obs: ObsBatch,
    infos: Vec<StepInfo>,
    /// The expert's actions at the current rollout step (imitation).
    pub(crate) labels: Vec<Action>,
    /// Whether a STOP would succeed at the current rollout step (STOP-head training).
    pub(crate) successes: Vec<bool>,
}

impl<E: VecEnv> Trainer<E> {
    /// A fresh run: weights from `config.seed`.
    pub fn new(config: TrainConfig, envs: E) -> TrainResult<Self> {
        config.validate()?;
        let device = Device::flex().autodiff();
        let model = ActorCritic::seeded(&config.net, &device, config.seed);
        let optimizer = AdamConfig::new()
            .with_epsilon(config.optimizer.adam_eps)
            .init();
        let n = envs.num_envs();
        let inference = Device::flex();
        let init = config.init_weights.clone();
        let mut trainer = Self {
            rng: ChaCha8Rng::seed_from_u64(config.seed ^ 0x7070_0000),
            state: PolicyState::zeros(n, config.net.hidden, &inference),
            keep: vec![0.0; n],
            obs: ObsBatch::zeros(&config.net, n),
            infos: vec![StepInfo::default(); n],
            labels: vec![Action::Stop; n],
            successes: vec![false; n],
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

    /// One update: rollout, GAE, the phase's learning. Returns its diagnostics.
    pub fn update(&mut self) -> TrainResult<UpdateMetrics> {
        let t0 = Instant::now();
        let env_before = self.envs.timings();
        let phase = self.phase();
        if !phase.uses_expert() {
            self.envs.release_expert();
        }
        // One inference copy of the network serves the rollout and its bootstrap value.
        let policy = Policy::new(&self.model, self.config.net.clone());
        let (inference_s, env_wall_s) = self.collect_rollout(&policy, phase)?;
        let t_learn = Instant::now();
        let (advantages, returns) = self.advantages(&policy)?;
        let mut m = UpdateMetrics {
            phase: phase.name().into(),
            ..UpdateMetrics::default()
        };
        phase.learn(self, &advantages, &returns, &mut m);
        check_finite(&m, self.updates + 1)?;
        m.learning_s = t_learn.elapsed().as_secs_f64();
        self.updates += 1;
        self.env_steps += self.config.batch_steps();
        let elapsed = t0.elapsed().as_secs_f64();
        self.wall_s += elapsed;
        let env_after = self.envs.timings();
        m.update = self.updates;
        m.env_steps = self.env_steps;
        m.wall_s = self.wall_s;
        m.steps_per_s = self.config.batch_steps() as f64 / elapsed;
        m.episodes = self.episodes;
        window_means(&self.window, &mut m);
        m.explained_variance = explained_variance(&self.rollout.values, &returns);
        m.sim_s = env_after.sim_s - env_before.sim_s;
        m.perception_s = env_after.perception_s - env_before.perception_s;
        m.env_wall_s = env_wall_s;
        m.inference_s = inference_s;
        Ok(m)
    }

    /// What this update trains: the STOP head for the first `stop_head.env_steps`, then the
    /// expert's imitation for the first `imitation.env_steps` (the two never share a run), then
    /// the critic alone for `ppo.critic_warmup_updates` updates, then PPO.
    fn phase<'a>(&self) -> &'a dyn TrainingPhase<E>
    where
        E: 'a,
    {
        if self.env_steps < self.config.stop_head.env_steps {
            &StopHeadTraining
        } else if self.env_steps < self.config.imitation.env_steps {
            &Imitation
        } else if self.env_steps < self.critic_warmup_end() {
            &CriticWarmup
        } else {
            &Ppo
        }
    }

    /// The environment step at which the critic's warm-up ends: `ppo.critic_warmup_updates`
    /// updates after the first that is not STOP-head training or imitation.
    fn critic_warmup_end(&self) -> u64 {
        let b = self.config.batch_steps();
        let start = self
            .config
            .stop_head
            .env_steps
            .max(self.config.imitation.env_steps);
        start.div_ceil(b) * b + self.config.ppo.critic_warmup_updates * b
    }

    /// Steps the environments `rollout_steps` times with the phase's actions (drawn from the
    /// current policy by the phase's selection), storing everything the phase learns from.
    /// Returns (inference, environment) wall seconds.
    fn collect_rollout(
        &mut self,
        policy: &Policy,
        phase: &dyn TrainingPhase<E>,
    ) -> TrainResult<(f64, f64)> {
        let selection = phase.selection();
        let (t, n) = (self.config.rollout_steps, self.envs.num_envs());
        let (h0, c0) = self.state.to_vecs();
        self.rollout.start(t, n, h0, c0);
        let (mut inference_s, mut env_s) = (0.0, 0.0);
        let mut actions = vec![Action::Stop; n];
        for _ in 0..t {
            let t_env = Instant::now();
            self.envs.observe(&self.config.net, &mut self.obs)?;
            env_s += t_env.elapsed().as_secs_f64();
            let t_inf = Instant::now();
            let out = policy.step(&self.obs, &mut self.state, &self.keep)?;
            inference_s += t_inf.elapsed().as_secs_f64();
            self.rollout.obs.extend(&self.obs);
            self.rollout.keep.extend_from_slice(&self.keep);
            phase.label_step(self, &out)?;
            for (i, a) in actions.iter_mut().enumerate() {
                let p: [f32; 4] = out.probs[4 * i..4 * i + 4].try_into().expect("4 actions");
                let p = phase.distribution(self, p, out.stop.get(i).copied());
                let sampled = choose(&p, selection, &mut self.rng);
                let (executed, stored) = phase.act(self, i, sampled);
                *a = executed;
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

    /// Stores one step's rewards and episode ends; episode ends zero the next state.
    fn record_step(&mut self) {
        let r = &mut self.rollout;
        let ends = EpisodeEnds {
            keep: &mut self.keep,
            window: &mut self.window,
            episodes: &mut self.episodes,
        };
        record_infos(&self.infos, &mut r.rewards, &mut r.dones, ends);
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
            self.config.ppo.gamma,
            self.config.ppo.gae_lambda,
        ))
    }

    /// Runs `step` on each minibatch of environments (`optimizer.minibatches` per epoch,
    /// reshuffled every epoch) and returns the means of its `K` statistics.
    pub(crate) fn epochs<const K: usize>(
        &mut self,
        step: impl FnMut(&mut Self, &[usize]) -> [f32; K],
    ) -> [f32; K] {
        self.epochs_until(step, |_| false)
    }

    /// As [`epochs`](Self::epochs), ending after the first epoch whose last minibatch's
    /// statistics satisfy `enough` (CleanRL's target-KL check).
    pub(crate) fn epochs_until<const K: usize>(
        &mut self,
        mut step: impl FnMut(&mut Self, &[usize]) -> [f32; K],
        enough: impl Fn(&[f32; K]) -> bool,
    ) -> [f32; K] {
        let n = self.rollout.envs;
        let per = n / self.config.optimizer.minibatches;
        let mut order: Vec<usize> = (0..n).collect();
        let mut sums = [0.0f32; K];
        let mut count = 0.0f32;
        for _ in 0..self.config.optimizer.epochs {
            order.shuffle(&mut self.rng);
            let mut last = [0.0f32; K];
            for envs in order.clone().chunks(per) {
                last = step(self, envs);
                sums.iter_mut().zip(last).for_each(|(s, v)| *s += v);
                count += 1.0;
            }
            if enough(&last) {
                break;
            }
        }
        sums.map(|s| s / count)
    }

    /// The network re-run over the whole rollout of `envs` from the rollout's initial state.
    /// Returns the outputs and the rollout indices they correspond to (time-major over `envs`).
    pub(crate) fn forward_sequences(
        &self,
        envs: &[usize],
    ) -> (aprr_policy::ActorCriticOutput, Vec<usize>) {
        let (hidden, index) = self.hidden_sequences(envs);
        (self.model.heads(hidden), index)
    }

    /// The LSTM's hidden states `[T * |envs|, hidden]` over the rollout of `envs` (time-major),
    /// from the rollout's initial state, and the rollout indices they correspond to.
    pub(crate) fn hidden_sequences(&self, envs: &[usize]) -> (Tensor<2>, Vec<usize>) {
        let (_, _, hidden, index) = self.sequences_of(&self.model, &self.device, envs);
        (hidden, index)
    }

    /// The critic head's value loss on the LSTM states `hidden` detached (its gradient reaches
    /// the critic head alone) against the `returns` of the rollout samples `index`, and its value.
    pub(crate) fn critic_loss(
        &self,
        hidden: Tensor<2>,
        index: &[usize],
        returns: &[f32],
    ) -> (Tensor<1>, f32) {
        let values = self.model.heads(hidden.detach()).values;
        let loss = value_regression(values, &gather(returns, index));
        let value = loss.clone().into_scalar::<f32>();
        (loss, value)
    }

    /// The observations of `envs`, the features `model` (on `device`) reads from them and its
    /// LSTM's hidden states over the rollout (time-major), and their rollout indices.
    pub(crate) fn sequences_of(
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
    pub(crate) fn gradient_step(&mut self, loss: Tensor<1>) -> f32 {
        let o = &self.config.optimizer;
        let mut grads = GradientsParams::from_grads(loss.backward(), &self.model);
        let norm = clip_global_norm(&self.model, &mut grads, o.max_grad_norm);
        self.model = self.optimizer.step(o.lr, self.model.clone(), grads);
        norm
    }
}

/// What a step's episode ends update besides the rollout: the LSTM keeps, the window of the
/// last episodes and the episode count.
pub(crate) struct EpisodeEnds<'a> {
    pub(crate) keep: &'a mut [f32],
    pub(crate) window: &'a mut VecDeque<EpisodeStats>,
    pub(crate) episodes: &'a mut u64,
}

/// Stores one step's rewards and episode ends (`dones`); an ended episode zeroes its
/// environment's keep and joins the window of the last [`STATS_WINDOW`] episodes.
pub(crate) fn record_infos(
    infos: &[StepInfo],
    rewards: &mut Vec<f32>,
    dones: &mut Vec<f32>,
    ends: EpisodeEnds<'_>,
) {
    for (i, info) in infos.iter().enumerate() {
        rewards.push(info.reward);
        dones.push(if info.done { 1.0 } else { 0.0 });
        ends.keep[i] = if info.done { 0.0 } else { 1.0 };
        if let Some(e) = info.episode {
            *ends.episodes += 1;
            ends.window.push_back(e);
            if ends.window.len() > STATS_WINDOW {
                ends.window.pop_front();
            }
        }
    }
}

/// The window's mean return, success rate and episode length into `m`.
pub(crate) fn window_means(window: &VecDeque<EpisodeStats>, m: &mut UpdateMetrics) {
    let w = window.len().max(1) as f32;
    m.mean_return = window.iter().map(|e| e.episode_return).sum::<f32>() / w;
    m.success_rate = window.iter().filter(|e| e.success).count() as f32 / w;
    m.mean_episode_steps = window.iter().map(|e| e.steps as f32).sum::<f32>() / w;
}

/// Fails on the first loss or gradient statistic of `m` that is not finite (update `update`).
pub(crate) fn check_finite(m: &UpdateMetrics, update: u64) -> TrainResult<()> {
    let fields = [
        ("the policy loss", m.policy_loss),
        ("the value loss", m.value_loss),
        ("the entropy", m.entropy),
        ("the approximate KL", m.approx_kl),
        ("the imitation loss", m.bc_loss),
        ("the STOP-head loss", m.stop_loss),
        ("the gradient norm", m.grad_norm),
    ];
    match fields.into_iter().find(|(_, v)| !v.is_finite()) {
        Some((field, value)) => Err(crate::TrainError::NonFinite {
            update,
            field,
            value,
        }),
        None => Ok(()),
    }
}

/// Access for checkpointing (in `train_checkpoint.rs`).
impl<E: VecEnv> Trainer<E> {
    pub(crate) fn parts(&self) -> (&ActorCritic, &ModuleOptimizer, TrainerState, &E) {
        let counters = [self.updates, self.env_steps, self.episodes];
        let state = TrainerState::capture(
            counters,
            self.wall_s,
            &self.rng,
            &self.state,
            &self.keep,
            &self.window,
        );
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
        [self.updates, self.env_steps, self.episodes] =
            [state.updates, state.env_steps, state.episodes];
        self.wall_s = state.wall_s;
        self.rng = state.rng_at(word_pos);
        self.state = state.policy_state(self.config.net.hidden);
        self.window = state.episode_window();
        self.keep = state.keep;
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
    fn a_non_finite_loss_or_gradient_stops_training_naming_it() {
        let ok = UpdateMetrics {
            explained_variance: f32::NAN, // constant returns: NaN is legitimate here
            ..UpdateMetrics::default()
        };
        assert!(check_finite(&ok, 3).is_ok());
        let diverged = UpdateMetrics {
            grad_norm: f32::NAN,
            ..UpdateMetrics::default()
        };
        let e = check_finite(&diverged, 7).unwrap_err().to_string();
        assert!(e.starts_with("update 7: the gradient norm is NaN"), "{e}");
        let inf = UpdateMetrics {
            value_loss: f32::INFINITY,
            ..UpdateMetrics::default()
        };
        assert!(
            check_finite(&inf, 1)
                .unwrap_err()
                .to_string()
                .contains("value loss is inf")
        );
    }
}

//! APRR's stage 2 (paper Sec. 3.4, Eq. 5-6): PPO on the Decision Net alone, on top of the frozen
//! stage-1 policy and the Rule Model. Each rollout step: the policy gives A_rl (its STOP gated by
//! its STOP head, when it has one) and its LSTM state h, Rule* (run by the environments on the
//! same percepts and told what was executed) gives A_rule, the Decision Net gives lambda and a
//! value from [h, A_rl, A_rule, F and D, the progress]; the action is sampled from A_final =
//! lambda A_rl + (1 - lambda) A_rule, and its log A_final(a) is kept. With the policy frozen,
//! A_rl and h are constants of the rollout: the update re-runs only the Decision Net (on shuffled
//! samples, it has no recurrence), with the PPO loss on the mixture's log-probabilities, so the
//! gradient reaches lambda through Eq. 5. With `aprr.finetune_explorer` the update also re-runs
//! the policy's Category Net (its actor head) on the rollout's LSTM states, so the gradient
//! reaches A_rl through Eq. 5 too (its own Adam, `aprr.explorer_lr`); the encoder and the LSTM
//! stay frozen, and the Decision Net reads A_rl as the rollout saw it.

use crate::error::{TrainError, TrainResult};
use crate::gae::compute_gae;
use crate::grad_clip::clip_global_norm;
use crate::held_driver_loss::{RL_DRAWN, RULE_DRAWN, draw_log_prob, held_driver_ppo_loss};
use crate::lambda_prior::{lambda_prior_kl, sigmoid_of};
use crate::objectnav_envs::ObjectNavEnvs;
use crate::ppo_loss::{LossCoefficients, LossTargets, normalize_advantages, ppo_loss_of_log_probs};
use crate::rollout::{explained_variance, gather};
use crate::train_config::TrainConfig;
use crate::trainer::{EpisodeEnds, TrainerState, check_finite, record_infos, window_means};
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::{EpisodeStats, StepInfo, VecEnv};
use aprr_policy::burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use aprr_policy::burn::prelude::*;
use aprr_policy::burn::tensor::activation::sigmoid;
use aprr_policy::{
    ActionSelection, ActorCritic, CheckpointMeta, DecisionNet, HeldDriver, MIN_PROB, ObsBatch,
    Policy, PolicyState, PolicyStep, append_decision_input, choose, float_tensor,
    gated_distribution, gated_distribution_tensor, load_checkpoint, mix, mixture_log_probs,
    rule_distribution, to_vec,
};
use aprr_types::Action;
use rand::SeedableRng;
use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;
use std::time::Instant;

/// One rollout of stage 2, time-major (`index = step * N + env`).
#[derive(Clone, Debug, Default)]
pub(crate) struct DecisionRollout {
    /// The Decision Net's inputs `[T * N * width]`.
    pub(crate) inputs: Vec<f32>,
    /// A_rl `[T * N * 4]`.
    pub(crate) a_rl: Vec<f32>,
    /// A_rule `[T * N * 4]`.
    pub(crate) a_rule: Vec<f32>,
    pub(crate) actions: Vec<i64>,
    /// PPO's log-probability of each sample's choice: `log A_final(a)`, or with a held driver
    /// the draw's (0 between draws).
    pub(crate) logp: Vec<f32>,
    /// With a held driver (`decision.hold_steps` > 1): per sample whether it is a draw
    /// (empty otherwise).
    pub(crate) draws: Vec<bool>,
    /// With a held driver: per sample its driver, `RL_DRAWN` or `RULE_DRAWN` (empty otherwise).
    pub(crate) drivers: Vec<i64>,
    pub(crate) values: Vec<f32>,
    pub(crate) rewards: Vec<f32>,
    pub(crate) dones: Vec<f32>,
    pub(crate) lambdas: Vec<f32>,
    pub(crate) overruled: Vec<bool>,
    /// The policy's LSTM state h of each sample `[T * N * hidden]`, the Category Net's input
    /// (kept only when it is fine-tuned).
    pub(crate) h: Vec<f32>,
    /// The STOP head's probability of each sample `[T * N]` (kept only when the Category Net
    /// is fine-tuned; empty without a head).
    pub(crate) stop_q: Vec<f32>,
}

/// A minibatch of stage-2 samples: the Decision Net's inputs (`width` each), the mixture's
/// parts and PPO's targets.
pub(crate) struct MixtureBatch<'a> {
    pub(crate) inputs: &'a [f32],
    pub(crate) width: usize,
    pub(crate) a_rl: &'a [f32],
    pub(crate) a_rule: &'a [f32],
    pub(crate) targets: LossTargets<'a>,
}

/// PPO's loss of the mixture (Eq. 5) the Decision Net gives on `batch`, its values and lambda's
/// logits: the log-probabilities are `log(lambda A_rl + (1 - lambda) A_rule)`, so the gradient
/// reaches lambda, and A_rl too when it is given as a tensor of the Category Net (`a_rl`;
/// `None`: the batch's).
pub(crate) fn mixture_ppo_loss(
    decision: &DecisionNet,
    batch: &MixtureBatch<'_>,
    a_rl: Option<Tensor<2>>,
    c: &LossCoefficients,
    device: &Device,
) -> (crate::ppo_loss::PpoLoss, Tensor<1>, Tensor<1>) {
    let b = batch.targets.actions.len();
    let out = decision.forward(batch.inputs, batch.width, device);
    let a_rl = a_rl.unwrap_or_else(|| float_tensor(batch.a_rl, [b, 4], device));
    let a_rule = float_tensor(batch.a_rule, [b, 4], device);
    let logits = out.lambda_logits;
    let logp_all = mixture_log_probs(sigmoid(logits.clone()), a_rl, a_rule);
    let loss = ppo_loss_of_log_probs(logp_all, out.values.clone(), &batch.targets, c);
    (loss, out.values, logits)
}

/// Rows `index` of `v`, a row-major array of rows of `k` values.
pub(crate) fn gather_rows(v: &[f32], k: usize, index: &[usize]) -> Vec<f32> {
    index
        .iter()
        .flat_map(|&i| v[i * k..(i + 1) * k].iter().copied())
        .collect()
}

/// One step's Decision Net inputs and mixture parts for all environments.
struct StepParts {
    inputs: Vec<f32>,
    a_rl: Vec<[f32; 4]>,
    a_rule: Vec<[f32; 4]>,
    ruled: Vec<Action>,
    /// The policy's LSTM states `[N * hidden]`.
    h: Vec<f32>,
}

/// Stage 2's trainer.
pub struct DecisionTrainer {
    pub(crate) config: TrainConfig,
    pub(crate) envs: ObjectNavEnvs,
    /// The frozen stage-1 policy (saved beside the Decision Net) and its metadata.
    pub(crate) explorer: ActorCritic,
    pub(crate) explorer_meta: CheckpointMeta,
    policy: Policy,
    pub(crate) state: PolicyState,
    pub(crate) keep: Vec<f32>,
    pub(crate) decision: DecisionNet,
    pub(crate) device: Device,
    pub(crate) optimizer: ModuleOptimizer,
    /// The Category Net's Adam when it is fine-tuned (`aprr.finetune_explorer`; the explorer
    /// then lives on the autodiff device).
    pub(crate) explorer_optimizer: Option<ModuleOptimizer>,
    pub(crate) rng: ChaCha8Rng,
    /// With a held driver: per environment who drives its current stretch.
    pub(crate) drivers: Vec<HeldDriver>,
    pub(crate) updates: u64,
    pub(crate) env_steps: u64,
    pub(crate) episodes: u64,
    pub(crate) wall_s: f64,
    pub(crate) window: VecDeque<EpisodeStats>,
    obs: ObsBatch,
    infos: Vec<StepInfo>,
    pub(crate) roll: DecisionRollout,
    pub(crate) width: usize,
}

impl DecisionTrainer {
    /// A fresh stage 2 on the stage-1 policy of `config.init_weights` (its network must be the
    /// config's `[net]`), the Decision Net from `config.seed`.
    pub fn new(config: TrainConfig, envs: ObjectNavEnvs) -> TrainResult<Self> {
        config.validate()?;
        let device = Device::flex().autodiff();
        let finetune = config.aprr.finetune_explorer;
        let path = std::path::Path::new(&config.init_weights);
        let at = if finetune {
            device.clone()
        } else {
            Device::flex()
        };
        let (explorer, explorer_meta) = load_checkpoint(path, &at)?;
        if explorer_meta.net != config.net {
            return Err(TrainError::Config {
                field: "init_weights".into(),
                message: format!(
                    "{}: the stage-1 policy's net_config differs from this config's [net]; stage 2 \
                     runs the policy as it was trained: copy its [net] (`aprr train --config ... \
                     --print-config` of its run)",
                    path.display()
                ),
            });
        }
        let decision =
            DecisionNet::seeded(&config.decision, config.net.hidden, &device, config.seed);
        let adam = || {
            AdamConfig::new()
                .with_epsilon(config.optimizer.adam_eps)
                .init()
        };
        let n = config.num_envs;
        let width = config.decision.input_len(config.net.hidden);
        Ok(Self {
            policy: Policy::new(&explorer, config.net.clone()),
            state: PolicyState::zeros(n, config.net.hidden, &Device::flex()),
            keep: vec![0.0; n],
            optimizer: adam(),
            explorer_optimizer: finetune.then(adam),
            rng: ChaCha8Rng::seed_from_u64(config.seed ^ 0x7070_0000),
            drivers: vec![HeldDriver::default(); n],
            obs: ObsBatch::zeros(&config.net, n),
            infos: vec![StepInfo::default(); n],
            roll: DecisionRollout::default(),
            width,
            explorer,
            explorer_meta,
            decision,
            device,
            envs,
            config,
            updates: 0,
            env_steps: 0,
            episodes: 0,
            wall_s: 0.0,
            window: VecDeque::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// Updates done.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Environment steps done.
    pub fn env_steps(&self) -> u64 {
        self.env_steps
    }

    /// Whether the budget is spent.
    pub fn finished(&self) -> bool {
        self.env_steps >= self.config.total_env_steps
    }

    /// The Decision Net being trained.
    pub fn decision(&self) -> &DecisionNet {
        &self.decision
    }

    /// One update: rollout with the mixture, GAE, PPO epochs on the Decision Net (its critic
    /// alone for the first `aprr.critic_warmup_updates`).
    pub fn update(&mut self) -> TrainResult<UpdateMetrics> {
        let t0 = Instant::now();
        let before = self.envs.timings();
        let net = self.decision.valid();
        let (inference_s, env_wall_s) = self.collect_rollout(&net)?;
        let t_learn = Instant::now();
        let last_values = self.bootstrap_values(&net)?;
        let p = &self.config.ppo;
        let (advantages, returns) = compute_gae(
            &self.roll.rewards,
            &self.roll.values,
            &self.roll.dones,
            &last_values,
            p.gamma,
            p.gae_lambda,
        );
        let warmup = self.updates < self.config.aprr.critic_warmup_updates;
        let mut m = UpdateMetrics {
            phase: if warmup {
                "decision-critic"
            } else {
                "decision"
            }
            .into(),
            ..UpdateMetrics::default()
        };
        self.measure_lambda_gradient(&advantages, &mut m);
        self.learn(&advantages, &returns, &mut m);
        check_finite(&m, self.updates + 1)?;
        if self.explorer_optimizer.is_some() {
            // The next rollout acts with the fine-tuned Category Net.
            self.refresh_policy();
        }
        m.learning_s = t_learn.elapsed().as_secs_f64();
        self.updates += 1;
        self.env_steps += self.config.batch_steps();
        let elapsed = t0.elapsed().as_secs_f64();
        self.wall_s += elapsed;
        self.fill_metrics(&mut m, elapsed, &returns, before, inference_s, env_wall_s);
        Ok(m)
    }

    /// Steps the environments `rollout_steps` times with actions sampled from A_final.
    fn collect_rollout(&mut self, net: &DecisionNet) -> TrainResult<(f64, f64)> {
        let (t, n) = (self.config.rollout_steps, self.config.num_envs);
        self.roll = DecisionRollout::default();
        let (mut inference_s, mut env_s) = (0.0, 0.0);
        let mut actions = vec![Action::Stop; n];
        for _ in 0..t {
            let t_env = Instant::now();
            self.envs.observe(&self.config.net, &mut self.obs)?;
            env_s += t_env.elapsed().as_secs_f64();
            let t_inf = Instant::now();
            let out = self.policy.step(&self.obs, &mut self.state, &self.keep)?;
            let parts = self.step_parts(&out, &self.state)?;
            let (lambdas, values) = self.decide(net, &parts.inputs);
            inference_s += t_inf.elapsed().as_secs_f64();
            for (i, a) in actions.iter_mut().enumerate() {
                let logp;
                (*a, logp) = self.sample_action(i, lambdas[i], &parts.a_rl[i], &parts.a_rule[i]);
                let r = &mut self.roll;
                r.actions.push(a.index() as i64);
                r.logp.push(logp);
                r.a_rl.extend_from_slice(&parts.a_rl[i]);
                r.a_rule.extend_from_slice(&parts.a_rule[i]);
                r.overruled.push(*a != parts.ruled[i]);
            }
            self.roll.inputs.extend_from_slice(&parts.inputs);
            if self.explorer_optimizer.is_some() {
                self.roll.h.extend_from_slice(&parts.h);
                self.roll.stop_q.extend_from_slice(&out.stop);
            }
            self.roll.values.extend_from_slice(&values);
            self.roll.lambdas.extend_from_slice(&lambdas);
            let t_env = Instant::now();
            self.envs.step(&actions, &mut self.infos)?;
            env_s += t_env.elapsed().as_secs_f64();
            self.record_step();
        }
        Ok((inference_s, env_s))
    }

    /// Environment `i`'s action under `lambda` and PPO's log-probability of the choice: sampled
    /// from A_final (Eq. 5) with its `log A_final(a)`; with a held driver, from the driver's
    /// distribution, drawn anew at every `hold_steps`-th step of the episode (the draw's log
    /// lambda or log (1 - lambda) there, 0 between draws).
    fn sample_action(
        &mut self,
        i: usize,
        lambda: f32,
        a_rl: &[f32; 4],
        a_rule: &[f32; 4],
    ) -> (Action, f32) {
        let hold = self.config.decision.hold_steps;
        if hold <= 1 {
            let p = mix(lambda, a_rl, a_rule);
            let a = choose(&p, ActionSelection::Sample, &mut self.rng);
            return (a, p[a.index()].max(MIN_PROB).ln());
        }
        let driver = &mut self.drivers[i];
        let draw = driver.step(hold, self.envs.episode_steps(i), lambda, &mut self.rng);
        let p = driver.distribution(a_rl, a_rule);
        let a = choose(p, ActionSelection::Sample, &mut self.rng);
        let rl = driver.rl;
        self.roll.draws.push(draw);
        self.roll
            .drivers
            .push(if rl { RL_DRAWN } else { RULE_DRAWN });
        (a, if draw { draw_log_prob(lambda, rl) } else { 0.0 })
    }

    /// The Decision Net's inputs and the mixture's parts of every environment at this step
    /// (`state`: the policy's state after the step `out` came from).
    fn step_parts(&self, out: &PolicyStep, state: &PolicyState) -> TrainResult<StepParts> {
        let n = self.config.num_envs;
        let hidden = self.config.net.hidden;
        let d = &self.config.decision;
        let h = state.to_vecs().0;
        let mut parts = StepParts {
            inputs: Vec::with_capacity(n * self.width),
            a_rl: Vec::with_capacity(n),
            a_rule: Vec::with_capacity(n),
            ruled: Vec::with_capacity(n),
            h: Vec::new(),
        };
        let mut stats = Vec::new();
        for i in 0..n {
            let actor: [f32; 4] = out.probs[4 * i..4 * i + 4].try_into().expect("4 actions");
            let a_rl = gated_distribution(&actor, out.stop.get(i).copied());
            let (ruled, own, map) = self.envs.rule_model(i).ok_or(TrainError::Config {
                field: "task.kind".into(),
                message: "stage 2 needs the environments' Rule Model".into(),
            })?;
            let a_rule = rule_distribution(ruled, &own, d.rule_one_hot);
            let hi = &h[i * hidden..(i + 1) * hidden];
            let steps = self.envs.episode_steps(i);
            let inputs = &mut parts.inputs;
            append_decision_input(d, hi, &a_rl, &a_rule, map, steps, &mut stats, inputs);
            parts.a_rl.push(a_rl);
            parts.a_rule.push(a_rule);
            parts.ruled.push(ruled);
        }
        parts.h = h;
        Ok(parts)
    }

    /// lambda and the value of each input row.
    fn decide(&self, net: &DecisionNet, inputs: &[f32]) -> (Vec<f32>, Vec<f32>) {
        let device = Device::flex();
        let out = net.forward(inputs, self.width, &device);
        (to_vec(sigmoid(out.lambda_logits)), to_vec(out.values))
    }

    /// The values of the observations after the rollout (GAE's bootstrap).
    fn bootstrap_values(&mut self, net: &DecisionNet) -> TrainResult<Vec<f32>> {
        self.envs.observe(&self.config.net, &mut self.obs)?;
        let mut state = self.state.clone();
        let out = self.policy.step(&self.obs, &mut state, &self.keep)?;
        let parts = self.step_parts(&out, &state)?;
        Ok(self.decide(net, &parts.inputs).1)
    }

    /// Stores one step's rewards and episode ends.
    fn record_step(&mut self) {
        let r = &mut self.roll;
        let ends = EpisodeEnds {
            keep: &mut self.keep,
            window: &mut self.window,
            episodes: &mut self.episodes,
        };
        record_infos(&self.infos, &mut r.rewards, &mut r.dones, ends);
    }

    /// PPO epochs on shuffled minibatches of the rollout's samples.
    fn learn(&mut self, advantages: &[f32], returns: &[f32], m: &mut UpdateMetrics) {
        let (p, o) = (self.config.ppo.clone(), self.config.optimizer.clone());
        let c = LossCoefficients::of(&p);
        let total = self.roll.actions.len();
        let per = (total / o.minibatches).max(1);
        let mut order: Vec<usize> = (0..total).collect();
        let (mut sums, mut count) = ([0.0f32; 6], 0.0f32);
        for _ in 0..o.epochs {
            order.shuffle(&mut self.rng);
            let mut kl = 0.0;
            for index in order.chunks(per) {
                let s = self.minibatch_step(index, advantages, returns, &c, p.normalize_advantages);
                sums.iter_mut().zip(s).for_each(|(a, v)| *a += v);
                count += 1.0;
                kl = s[3];
            }
            if p.target_kl > 0.0 && kl > p.target_kl {
                break;
            }
        }
        let [pl, vl, en, kl, cf, gn] = sums.map(|s| s / count.max(1.0));
        (m.policy_loss, m.value_loss, m.entropy) = (pl, vl, en);
        (m.approx_kl, m.clipfrac, m.grad_norm) = (kl, cf, gn);
    }

    /// One gradient step on the samples `index`; returns policy loss, value loss, entropy,
    /// approximate KL, clip fraction and the gradient norm.
    fn minibatch_step(
        &mut self,
        index: &[usize],
        advantages: &[f32],
        returns: &[f32],
        c: &LossCoefficients,
        normalize: bool,
    ) -> [f32; 6] {
        let (w, dev) = (self.width, self.device.clone());
        let r = &self.roll;
        let rows = |v: &[f32], k: usize| gather_rows(v, k, index);
        let mut adv = gather(advantages, index);
        if normalize {
            normalize_advantages(&mut adv);
        }
        let held = !r.draws.is_empty();
        let choices = if held { &r.drivers } else { &r.actions };
        let (actions, old_logp) = (gather(choices, index), gather(&r.logp, index));
        let (old_values, ret) = (gather(&r.values, index), gather(returns, index));
        let batch = MixtureBatch {
            inputs: &rows(&r.inputs, w),
            width: w,
            a_rl: &rows(&r.a_rl, 4),
            a_rule: &rows(&r.a_rule, 4),
            targets: LossTargets {
                actions: &actions,
                old_logp: &old_logp,
                old_values: &old_values,
                advantages: &adv,
                returns: &ret,
            },
        };
        let warmup = self.updates < self.config.aprr.critic_warmup_updates;
        let a_rl = self.category_distribution(index);
        let (loss, values, logits) = if held {
            let draws = gather(&r.draws, index);
            held_driver_ppo_loss(&self.decision, &batch, &draws, c, &dev)
        } else {
            mixture_ppo_loss(&self.decision, &batch, a_rl, c, &dev)
        };
        let prior = self.config.aprr.lambda_prior_coef;
        let total = if warmup {
            // The critic's warm-up: its value loss alone, lambda untouched.
            crate::ppo_loss::value_regression(values, &ret) * c.value
        } else if prior > 0.0 {
            let lambda0 = sigmoid_of(self.config.decision.lambda_bias);
            loss.total + lambda_prior_kl(logits, lambda0) * prior
        } else {
            loss.total
        };
        let mut raw = total.backward();
        let mut grads = GradientsParams::from_module(&mut raw, &self.decision);
        let max_norm = self.config.optimizer.max_grad_norm;
        let norm = clip_global_norm(&self.decision, &mut grads, max_norm);
        let lr = self.config.optimizer.lr;
        self.decision = self.optimizer.step(lr, self.decision.clone(), grads);
        if let Some(opt) = self.explorer_optimizer.as_mut().filter(|_| !warmup) {
            let mut grads = GradientsParams::from_module(&mut raw, &self.explorer);
            clip_global_norm(&self.explorer, &mut grads, max_norm);
            let lr = f64::from(self.config.aprr.explorer_lr);
            self.explorer = opt.step(lr, self.explorer.clone(), grads);
        }
        [
            loss.policy,
            loss.value,
            loss.entropy,
            loss.approx_kl,
            loss.clipfrac,
            norm,
        ]
    }

    /// The inference copy of the policy, from the explorer's current weights.
    pub(crate) fn refresh_policy(&mut self) {
        self.policy = Policy::new(&self.explorer, self.config.net.clone());
    }

    /// A_rl `[b, 4]` of the samples `index` from the Category Net being fine-tuned, on their
    /// rollout LSTM states (`None` when it is frozen).
    fn category_distribution(&self, index: &[usize]) -> Option<Tensor<2>> {
        self.explorer_optimizer.as_ref()?;
        let hidden = self.config.net.hidden;
        let r = &self.roll;
        let h = gather_rows(&r.h, hidden, index);
        let h = float_tensor(&h, [index.len(), hidden], &self.device);
        let logits = self.explorer.heads(h).logits;
        let q = (!r.stop_q.is_empty()).then(|| gather(&r.stop_q, index));
        Some(gated_distribution_tensor(logits, q.as_deref()))
    }

    /// The update's counters, episode statistics, lambda's statistics and timings.
    fn fill_metrics(
        &self,
        m: &mut UpdateMetrics,
        elapsed: f64,
        returns: &[f32],
        before: crate::vec_env::EnvTimings,
        inference_s: f64,
        env_wall_s: f64,
    ) {
        let after = self.envs.timings();
        let l = &self.roll.lambdas;
        let mean = l.iter().sum::<f32>() / l.len().max(1) as f32;
        let var = l.iter().map(|x| (x - mean).powi(2)).sum::<f32>() / l.len().max(1) as f32;
        m.update = self.updates;
        m.env_steps = self.env_steps;
        m.wall_s = self.wall_s;
        m.steps_per_s = self.config.batch_steps() as f64 / elapsed;
        m.episodes = self.episodes;
        window_means(&self.window, m);
        m.explained_variance = explained_variance(&self.roll.values, returns);
        m.sim_s = after.sim_s - before.sim_s;
        m.perception_s = after.perception_s - before.perception_s;
        m.env_wall_s = env_wall_s;
        m.inference_s = inference_s;
        m.lambda_mean = mean;
        m.lambda_std = var.sqrt();
        let o = &self.roll.overruled;
        m.overrule_share = o.iter().filter(|&&x| x).count() as f32 / o.len().max(1) as f32;
    }

    /// F and D at the agent's cell (the Decision Net's first two statistics) and lambda at every
    /// step of the last rollout (empty without the statistics).
    pub fn lambda_points(&self) -> Vec<crate::lambda_plot::LambdaPoint> {
        if !self.config.decision.map_stats {
            return Vec::new();
        }
        let at = self.config.net.hidden + 2 * 4;
        self.roll
            .inputs
            .chunks(self.width)
            .zip(&self.roll.lambdas)
            .map(|(row, &l)| (row[at], row[at + 1], l))
            .collect()
    }

    /// The trainer's counters and states, for a checkpoint.
    pub(crate) fn trainer_state(&self) -> TrainerState {
        let counters = [self.updates, self.env_steps, self.episodes];
        let mut s = TrainerState::capture(
            counters,
            self.wall_s,
            &self.rng,
            &self.state,
            &self.keep,
            &self.window,
        );
        if self.config.decision.hold_steps > 1 {
            s.rl_drives = self.drivers.iter().map(|d| d.rl).collect();
        }
        s
    }

    /// Restores what [`trainer_state`](Self::trainer_state) saved (`word_pos`: the RNG's).
    pub(crate) fn restore_state(&mut self, s: TrainerState, word_pos: u128) {
        [self.updates, self.env_steps, self.episodes] = [s.updates, s.env_steps, s.episodes];
        self.wall_s = s.wall_s;
        self.rng = s.rng_at(word_pos);
        self.state = s.policy_state(self.config.net.hidden);
        self.window = s.episode_window();
        self.keep = s.keep;
        if s.rl_drives.len() == self.drivers.len() {
            self.drivers = s.rl_drives.iter().map(|&rl| HeldDriver { rl }).collect();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_policy::{DecisionConfig, decision_input};
    use rand::Rng;

    const RIGHT: [f32; 4] = [0.0, 0.9, 0.05, 0.05]; // MOVE_FORWARD, the right action in both kinds
    const WRONG: [f32; 4] = [0.0, 0.05, 0.05, 0.9];
    /// The small task's two kinds of state: (input, A_rl, A_rule). In the first the policy is
    /// right and the rules wrong, in the second the reverse.
    const KINDS: [(f32, [f32; 4], [f32; 4]); 2] = [(1.0, RIGHT, WRONG), (-1.0, WRONG, RIGHT)];

    fn small_config() -> DecisionConfig {
        DecisionConfig {
            hidden: 16,
            map_stats: false,
            ..DecisionConfig::default()
        }
    }

    fn lambda_of(net: &DecisionNet, x: f32, a_rl: &[f32; 4], a_rule: &[f32; 4]) -> f32 {
        let mut input = Vec::new();
        decision_input(&[x], a_rl, a_rule, &[], 0.0, &mut input);
        let width = small_config().input_len(1);
        let out = net.valid().forward(&input, width, &Device::flex());
        to_vec(sigmoid(out.lambda_logits))[0]
    }

    /// The mixture's chance of the right action, averaged over the two kinds.
    fn success(net: &DecisionNet) -> f32 {
        KINDS
            .iter()
            .map(|(x, a, b)| mix(lambda_of(net, *x, a, b), a, b)[1])
            .sum::<f32>()
            / 2.0
    }

    /// 60 updates of PPO on the mixture (2 epochs of 64 samples, lr 1e-2) from lambda 0.12,
    /// `reward(action, rng)` per sample, `prior` the weight of the pull towards lambda0.
    fn train_small(prior: f32, reward: impl Fn(usize, &mut ChaCha8Rng) -> f32) -> DecisionNet {
        let config = small_config();
        let device = Device::flex().autodiff();
        let mut net = DecisionNet::seeded(&config, 1, &device, 7);
        let mut optimizer = AdamConfig::new().init();
        let width = config.input_len(1);
        let c = LossCoefficients {
            clip: 0.2,
            value: 0.5,
            entropy: 0.0,
            clip_value: false,
        };
        let lambda0 = sigmoid_of(config.lambda_bias);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..60 {
            let (mut inputs, mut a_rl, mut a_rule) = (Vec::new(), Vec::new(), Vec::new());
            let (mut actions, mut logp, mut rewards) = (Vec::new(), Vec::new(), Vec::new());
            for k in 0..64 {
                let (x, a, b) = KINDS[k % 2];
                let p = mix(lambda_of(&net, x, &a, &b), &a, &b);
                let action = aprr_policy::sample_index(&p, rng.random::<f32>());
                decision_input(&[x], &a, &b, &[], 0.0, &mut inputs);
                a_rl.extend_from_slice(&a);
                a_rule.extend_from_slice(&b);
                actions.push(action as i64);
                logp.push(p[action].max(MIN_PROB).ln());
                rewards.push(reward(action, &mut rng));
            }
            let values = to_vec(net.valid().forward(&inputs, width, &Device::flex()).values);
            let mut adv: Vec<f32> = rewards.iter().zip(&values).map(|(r, v)| r - v).collect();
            normalize_advantages(&mut adv);
            for _ in 0..2 {
                let batch = MixtureBatch {
                    inputs: &inputs,
                    width,
                    a_rl: &a_rl,
                    a_rule: &a_rule,
                    targets: LossTargets {
                        actions: &actions,
                        old_logp: &logp,
                        old_values: &values,
                        advantages: &adv,
                        returns: &rewards,
                    },
                };
                let (loss, _, logits) = mixture_ppo_loss(&net, &batch, None, &c, &device);
                let total = loss.total + lambda_prior_kl(logits, lambda0) * prior;
                let grads = GradientsParams::from_grads(total.backward(), &net);
                net = optimizer.step(1e-2, net, grads);
            }
        }
        net
    }

    /// Reward 1 for the right action: starting near the rules (lambda 0.12), PPO on the
    /// mixture raises lambda where the policy is right and lowers it where the rules are, and
    /// the mixture's success rises.
    #[test]
    fn ppo_on_the_mixture_learns_where_to_trust_the_policy() {
        let before = success(&DecisionNet::seeded(&small_config(), 1, &Device::flex(), 7));
        let net = train_small(0.0, |action, _| f32::from(u8::from(action == 1)));
        let trust_policy = lambda_of(&net, 1.0, &RIGHT, &WRONG);
        let trust_rules = lambda_of(&net, -1.0, &WRONG, &RIGHT);
        assert!(
            trust_policy > 0.6,
            "lambda where the policy is right: {trust_policy}"
        );
        assert!(
            trust_rules < 0.1,
            "lambda where the rules are right: {trust_rules}"
        );
        let after = success(&net);
        assert!(after > before + 0.2, "success {before} -> {after}");
    }

    /// With the pull towards lambda0 (`aprr.lambda_prior_coef`) a real signal still moves
    /// lambda (the policy is trusted where it is right), while rewards that do not depend on the
    /// action leave lambda near 0.12 in both kinds of state.
    #[test]
    fn the_prior_keeps_lambda_near_its_start_unless_the_advantages_pay() {
        let net = train_small(0.1, |action, _| f32::from(u8::from(action == 1)));
        let trust_policy = lambda_of(&net, 1.0, &RIGHT, &WRONG);
        assert!(
            trust_policy > 0.5,
            "lambda where the policy is right: {trust_policy}"
        );
        let noise = train_small(0.1, |_, rng| rng.random::<f32>());
        for (x, a, b) in KINDS {
            let l = lambda_of(&noise, x, &a, &b);
            assert!((0.05..0.25).contains(&l), "lambda on noise, kind {x}: {l}");
        }
    }
}

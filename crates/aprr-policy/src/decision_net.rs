//! APRR's Decision Net (paper Sec. 3.4, Fig. 3): an MLP on the exploration policy's LSTM state
//! h, its action distribution A_rl, the Rule Model's A_rule, the map statistics F and D
//! ([`visit_stats_into`](crate::visit_stats_into)) and the episode's progress, giving
//! lambda = sigmoid(.) in [0, 1], the weight of A_rl in A_final = lambda A_rl + (1 - lambda)
//! A_rule (Eq. 5, `mixture.rs`); beside it its own critic on the same inputs (stage 2's value).

use crate::actor_critic::float_tensor;
use crate::net_config::ACTIONS;
use crate::visit_stats::visit_stats_len;
use burn::module::Param;
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;
use serde::{Deserialize, Serialize};

/// The Decision Net's sizes and inputs. Defaults train on 2 cores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DecisionConfig {
    /// Width of the two hidden layers (of the lambda MLP and of its critic alike).
    pub hidden: usize,
    /// Initial bias of lambda's logit: sigmoid(-2) = 0.12, so training starts near Rule*'s
    /// behaviour (the greedy A_final is Rule*'s choice wherever A_rule puts 0.7 on it).
    pub lambda_bias: f32,
    /// Read F and D (the map statistics); off = the "Decision Net without F and D" ablation.
    pub map_stats: bool,
    /// Sides (map cells, odd) of the square windows F and D are pooled over, beside the
    /// agent's own cell (5 cm cells: 1 m, 3 m and 8 m).
    pub windows: Vec<usize>,
    /// Steps that make the episode's progress input 1 (the episode's step limit).
    pub progress_steps: u32,
    /// A_rule = w one-hot(Rule*'s choice) + (1 - w) Rule*'s own distribution (0.75 on its
    /// choice): how sharp the Rule Model is when sampled (0.8: 0.95 on its choice). Rule*'s
    /// choice stays the argmax whatever w.
    pub rule_one_hot: f32,
    /// Steps one draw of who drives holds (ours, an experiment; 1 = Eq. 5 at every step, the
    /// paper's). With K > 1, at every K-th step of an episode a draw with probability lambda
    /// makes the Category Net the driver for the next K steps, else the Rule Model, and each
    /// step's action is sampled from the driver's distribution alone: in marginal a step's
    /// action still follows A_final at the draw's lambda, but each of the Decision Net's choices
    /// moves the return over K steps. Stage 2's PPO then learns on the draws (log lambda or
    /// log (1 - lambda)); the agent holds the driver the same way when it samples. Left out of a
    /// checkpoint's metadata at 1, so those files are what they were before the option.
    #[serde(skip_serializing_if = "is_one")]
    pub hold_steps: u32,
}

fn is_one(k: &u32) -> bool {
    *k == 1
}

impl Default for DecisionConfig {
    fn default() -> Self {
        Self {
            hidden: 64,
            lambda_bias: -2.0,
            map_stats: true,
            windows: vec![21, 61, 161],
            progress_steps: 800,
            rule_one_hot: 0.8,
            hold_steps: 1,
        }
    }
}

impl DecisionConfig {
    /// Checks every field's range, naming the field.
    pub fn validate(&self) -> Result<(), String> {
        if !(1..=4096).contains(&self.hidden) {
            return Err(format!(
                "decision.hidden = {} is out of range, expected 1..=4096",
                self.hidden
            ));
        }
        if !(self.lambda_bias.is_finite() && (-20.0..=20.0).contains(&self.lambda_bias)) {
            return Err(format!(
                "decision.lambda_bias = {} is out of range, expected -20..=20",
                self.lambda_bias
            ));
        }
        if self.windows.len() > 8 {
            return Err(format!(
                "decision.windows has {} sizes, expected at most 8",
                self.windows.len()
            ));
        }
        if let Some(w) = self
            .windows
            .iter()
            .find(|&&w| w == 0 || w % 2 == 0 || w > 961)
        {
            return Err(format!(
                "decision.windows holds {w}, expected odd sizes in 1..=961 cells"
            ));
        }
        if !(0.0..=1.0).contains(&self.rule_one_hot) {
            return Err(format!(
                "decision.rule_one_hot = {} is out of range, expected 0..=1",
                self.rule_one_hot
            ));
        }
        if !(1..=800).contains(&self.hold_steps) {
            return Err(format!(
                "decision.hold_steps = {} is out of range, expected 1..=800",
                self.hold_steps
            ));
        }
        if self.progress_steps == 0 {
            return Err("decision.progress_steps = 0 is out of range, expected >= 1".into());
        }
        Ok(())
    }

    /// Map statistics read (0 without F and D).
    pub fn stats_len(&self) -> usize {
        if self.map_stats {
            visit_stats_len(self.windows.len())
        } else {
            0
        }
    }

    /// The input width for an exploration policy of LSTM width `policy_hidden`: h, A_rl,
    /// A_rule, the statistics, the progress.
    pub fn input_len(&self, policy_hidden: usize) -> usize {
        policy_hidden + 2 * ACTIONS + self.stats_len() + 1
    }
}

/// One step's inputs of the Decision Net, written in the order [`DecisionConfig::input_len`]
/// counts them.
pub fn decision_input(
    h: &[f32],
    a_rl: &[f32; ACTIONS],
    a_rule: &[f32; ACTIONS],
    stats: &[f32],
    progress: f32,
    out: &mut Vec<f32>,
) {
    out.extend_from_slice(h);
    out.extend_from_slice(a_rl);
    out.extend_from_slice(a_rule);
    out.extend_from_slice(stats);
    out.push(progress.clamp(0.0, 1.0));
}

/// Appends one step's inputs under `config` to `out`, as both the agent and stage 2's trainer
/// build them: h, A_rl, A_rule, F and D of the Rule Model's `map` around the agent (when
/// `config.map_stats`; `scratch` holds them), and the progress after `steps` steps.
#[allow(clippy::too_many_arguments)]
pub fn append_decision_input(
    config: &DecisionConfig,
    h: &[f32],
    a_rl: &[f32; ACTIONS],
    a_rule: &[f32; ACTIONS],
    map: &aprr_map::SemanticMap,
    steps: usize,
    scratch: &mut Vec<f32>,
    out: &mut Vec<f32>,
) {
    scratch.clear();
    if config.map_stats {
        crate::visit_stats::visit_stats_into(map, &config.windows, scratch);
    }
    let progress = steps as f32 / config.progress_steps as f32;
    decision_input(h, a_rl, a_rule, scratch, progress, out);
}

/// What one pass gives for `b` inputs.
#[derive(Clone, Debug)]
pub struct DecisionOutput {
    /// lambda's logits `[b]` (lambda = sigmoid).
    pub lambda_logits: Tensor<1>,
    /// The critic's values `[b]`.
    pub values: Tensor<1>,
}

/// The network: a two-layer MLP to lambda's logit and a two-layer critic.
#[derive(Module, Debug)]
pub struct DecisionNet {
    lambda1: Linear,
    lambda2: Linear,
    lambda_out: Linear,
    critic1: Linear,
    critic2: Linear,
    critic_out: Linear,
}

impl DecisionNet {
    /// A network for an exploration policy of LSTM width `policy_hidden`, initialised from the
    /// device's generator, with lambda's output bias set to `config.lambda_bias` and its weights
    /// scaled down (x 0.1), so that lambda starts near sigmoid(bias) everywhere.
    pub fn new(config: &DecisionConfig, policy_hidden: usize, device: &Device) -> Self {
        // Drawing while another thread's `seeded` draws would change both networks.
        let _guard = crate::actor_critic::INIT_LOCK
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        Self::build(config, policy_hidden, device).drawn(config, policy_hidden, device)
    }

    /// `self` with every parameter drawn (burn draws at first use, which would be outside the
    /// lock; see `ActorCritic::seeded`), in the order a first forward always did.
    fn drawn(self, config: &DecisionConfig, policy_hidden: usize, device: &Device) -> Self {
        let width = config.input_len(policy_hidden);
        drop(self.forward(&vec![0.0; width], width, device));
        self
    }

    /// The layers, drawing from the device's generator (callers hold `INIT_LOCK`).
    fn build(config: &DecisionConfig, policy_hidden: usize, device: &Device) -> Self {
        let (n, h) = (config.input_len(policy_hidden), config.hidden);
        let lin = |i, o| LinearConfig::new(i, o).init(device);
        let mut lambda_out: Linear = lin(h, 1);
        let small = (lambda_out.weight.val() * 0.1).detach();
        lambda_out.weight = Param::from_tensor(small);
        lambda_out.bias = Some(Param::from_tensor(Tensor::from_data(
            [config.lambda_bias],
            device,
        )));
        Self {
            lambda1: lin(n, h),
            lambda2: lin(h, h),
            lambda_out,
            critic1: lin(n, h),
            critic2: lin(h, h),
            critic_out: lin(h, 1),
        }
    }

    /// As [`new`](Self::new), the weights drawn from `seed`: the same seed gives the same
    /// network, whatever else runs in the process.
    pub fn seeded(
        config: &DecisionConfig,
        policy_hidden: usize,
        device: &Device,
        seed: u64,
    ) -> Self {
        let _guard = crate::actor_critic::INIT_LOCK
            .lock()
            .unwrap_or_else(|e| e.into_inner());
        device.seed(seed);
        Self::build(config, policy_hidden, device).drawn(config, policy_hidden, device)
    }

    /// lambda's logits and the values of `b` inputs (`inputs.len() == b * width`).
    pub fn forward(&self, inputs: &[f32], width: usize, device: &Device) -> DecisionOutput {
        let b = inputs.len() / width;
        let x = float_tensor(inputs, [b, width], device);
        let l = relu(self.lambda2.forward(relu(self.lambda1.forward(x.clone()))));
        let c = relu(self.critic2.forward(relu(self.critic1.forward(x))));
        DecisionOutput {
            lambda_logits: self.lambda_out.forward(l).flatten(0, 1),
            values: self.critic_out.forward(c).flatten(0, 1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::activation::sigmoid;

    #[test]
    fn lambda_starts_near_the_configured_bias() {
        let device = Device::flex();
        let config = DecisionConfig::default();
        let net = DecisionNet::new(&config, 16, &device);
        let w = config.input_len(16);
        let inputs: Vec<f32> = (0..3 * w).map(|i| ((i * 37) % 11) as f32 / 11.0).collect();
        let out = net.forward(&inputs, w, &device);
        let lambda = crate::to_vec(sigmoid(out.lambda_logits));
        assert_eq!(lambda.len(), 3);
        for l in lambda {
            assert!((l - 0.119).abs() < 0.05, "{l}");
        }
    }

    /// A seeded network is the same while other threads build unseeded ones (a stage-2 resume
    /// beside another run in one process once changed that run's Decision Net).
    #[test]
    fn seeded_weights_ignore_other_threads_drawing() {
        let device = Device::flex();
        let config = DecisionConfig::default();
        let weights = |net: &DecisionNet| crate::to_vec(net.lambda1.weight.val());
        let alone = weights(&DecisionNet::seeded(&config, 16, &device, 7));
        let seeded: Vec<_> = std::thread::scope(|s| {
            for _ in 0..2 {
                s.spawn(|| {
                    for _ in 0..200 {
                        DecisionNet::new(&config, 16, &device);
                    }
                });
            }
            (0..100)
                .map(|_| weights(&DecisionNet::seeded(&config, 16, &device, 7)))
                .collect()
        });
        assert!(seeded.iter().all(|w| *w == alone));
    }

    #[test]
    fn bad_fields_are_refused_by_name() {
        let even = DecisionConfig {
            windows: vec![20],
            ..DecisionConfig::default()
        };
        assert!(even.validate().unwrap_err().contains("decision.windows"));
        let zero = DecisionConfig {
            hidden: 0,
            ..DecisionConfig::default()
        };
        assert!(zero.validate().unwrap_err().contains("decision.hidden = 0"));
        assert!(DecisionConfig::default().validate().is_ok());
        let no_stats = DecisionConfig {
            map_stats: false,
            ..DecisionConfig::default()
        };
        assert_eq!(no_stats.input_len(128), 128 + 8 + 1);
        assert_eq!(DecisionConfig::default().input_len(128), 128 + 8 + 11 + 1);
    }
}

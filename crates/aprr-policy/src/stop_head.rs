//! A separate STOP classifier (ours, [`NetConfig::stop_head`] > 0): a two-layer MLP giving the
//! probability that a STOP now succeeds. It reads the trunk's features and the LSTM state, both
//! detached (training it leaves the policy's moves as they are), the raw pose inputs (with the map
//! fields: the agent's distance to the object seen on a start receptacle) and three statistics
//! of the target-object mask: TASK.md's success check is "near a viewpoint and the target covers >=
//! 0.001 of the frame", which the actor's STOP probability, competing with the moves in one
//! softmax and trained on one label per success state, learned only loosely (docs/RESULTS.md).

use crate::actor_critic::float_tensor;
use crate::net_config::{IMAGE_CHANNELS, NetConfig};
use crate::obs_batch::ObsBatch;
use burn::nn::{Linear, LinearConfig};
use burn::prelude::*;
use burn::tensor::activation::relu;

/// Statistics of the target-object mask channel the head reads (see [`mask_stats`]).
pub const MASK_STATS: usize = 3;

/// The TASK.md's coverage threshold of a success (fraction of the frame).
const COVERAGE_THRESHOLD: f32 = 0.001;

/// The classifier.
#[derive(Module, Debug)]
pub struct StopHead {
    hidden: Linear,
    out: Linear,
}

impl StopHead {
    /// A freshly initialised head for trunk features of width `features`.
    pub fn new(config: &NetConfig, features: usize, device: &Device) -> Self {
        let inputs = features + config.hidden + config.pose_len() + MASK_STATS;
        Self {
            hidden: LinearConfig::new(inputs, config.stop_head).init(device),
            out: LinearConfig::new(config.stop_head, 1).init(device),
        }
    }

    /// STOP logits `[n]` from trunk features `[n, F]` and LSTM states `[n, hidden]` (both
    /// detached here) and the observations they came from.
    pub fn forward(
        &self,
        config: &NetConfig,
        obs: &ObsBatch,
        features: Tensor<2>,
        h: Tensor<2>,
        device: &Device,
    ) -> Tensor<1> {
        let pose = float_tensor(&obs.pose, [obs.n, config.pose_len()], device);
        let x = Tensor::cat(
            vec![
                features.detach(),
                h.detach(),
                pose,
                mask_stats(config, obs, device),
            ],
            1,
        );
        self.out.forward(relu(self.hidden.forward(x))).flatten(0, 1)
    }
}

/// `[n, 3]` per observation: ln(1 + coverage / 0.001) of the target-object mask (the TASK.md's
/// threshold at ln 2), and the mask-weighted mean and the minimum of the depth channel (depth /
/// max depth) over the cells the mask touches, 1 where the mask is empty.
pub fn mask_stats(config: &NetConfig, obs: &ObsBatch, device: &Device) -> Tensor<2> {
    let (n, plane) = (obs.n, config.image_height * config.image_width);
    let image = float_tensor(&obs.image, [n, IMAGE_CHANNELS, plane], device);
    let depth = image.clone().narrow(1, 0, 1).flatten::<2>(1, 2);
    let mask = image.narrow(1, 1, 1).flatten::<2>(1, 2);
    let mass = mask.clone().sum_dim(1);
    let coverage = (mass.clone() / (plane as f32 * COVERAGE_THRESHOLD) + 1.0).log();
    let empty = mass.clone().lower_equal_elem(0.0).float();
    let mean_depth = (mask.clone() * depth.clone()).sum_dim(1) / mass.clamp_min(1e-6) + empty;
    let outside = mask.lower_equal_elem(0.0).float();
    let min_depth = (depth + outside).min_dim(1).clamp_max(1.0);
    Tensor::cat(vec![coverage, mean_depth.clamp_max(1.0), min_depth], 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actor_critic::to_vec;

    #[test]
    fn mask_stats_read_coverage_and_depth_under_the_mask() {
        let config = NetConfig::default();
        let plane = config.image_height * config.image_width;
        let mut obs = ObsBatch::zeros(&config, 2);
        // Observation 0: depth 0.5 everywhere, the mask covering 2.4 cells (0.002 of the frame)
        // with depth 0.2 under the full cells.
        obs.image[..plane].fill(0.5);
        obs.image[0] = 0.2;
        obs.image[1] = 0.2;
        obs.image[plane] = 1.0;
        obs.image[plane + 1] = 1.0;
        obs.image[plane + 2] = 0.4;
        let device = Device::flex();
        let s = to_vec(mask_stats(&config, &obs, &device));
        let coverage = (2.4 / plane as f32 / 0.001 + 1.0).ln();
        assert!((s[0] - coverage).abs() < 1e-5, "coverage {}", s[0]);
        let mean = (0.2 + 0.2 + 0.4 * 0.5) / 2.4;
        assert!((s[1] - mean).abs() < 1e-5, "mean depth {}", s[1]);
        assert!((s[2] - 0.2).abs() < 1e-6, "min depth {}", s[2]);
        // Observation 1: no mask at all.
        assert_eq!(&s[3..], &[0.0, 1.0, 1.0]);
    }
}

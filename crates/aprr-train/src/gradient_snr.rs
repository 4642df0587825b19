//! Whether any direction of the Decision Net's weights carries a signal one update can see (ours,
//! a diagnostic of stage 2, `decision_grad_snr` in `metrics.jsonl`). The gradient of PPO's
//! surrogate at the rollout's policy (ratio 1: `-sum A log pi / n`) is summed from blocks of
//! consecutive steps of one environment; its squared norm over the trace of its variance, taken
//! from the blocks' spread, is about 1 when the gradient is noise (its expected squared norm is
//! then that trace) and `1 + |G|^2 / tr Var` when the advantages agree on a direction. Unlike
//! `lambda_gradient.rs`, which looks along chosen shifts of lambda, this covers every direction
//! of the lambda MLP at once.

use aprr_policy::burn::module::{Module, ModuleVisitor, Param};
use aprr_policy::burn::optim::GradientsParams;
use aprr_policy::burn::prelude::*;

/// `|sum_b g_b|^2` over `k / (k - 1) sum_b |g_b - mean|^2` for the blocks' gradients `g_b`
/// (all of one length); 0 with fewer than two blocks or no spread.
pub(crate) fn signal_to_noise(blocks: &[Vec<f32>]) -> f32 {
    let k = blocks.len();
    let Some(d) = blocks.first().map(Vec::len) else {
        return 0.0;
    };
    if k < 2 {
        return 0.0;
    }
    let mut total = vec![0.0f64; d];
    for g in blocks {
        total
            .iter_mut()
            .zip(g)
            .for_each(|(t, &v)| *t += f64::from(v));
    }
    let mean: Vec<f64> = total.iter().map(|t| t / k as f64).collect();
    let spread: f64 = blocks
        .iter()
        .flat_map(|g| {
            g.iter()
                .zip(&mean)
                .map(|(&v, m)| (f64::from(v) - m).powi(2))
        })
        .sum();
    let var_trace = spread * k as f64 / (k - 1) as f64;
    let signal: f64 = total.iter().map(|t| t * t).sum();
    if var_trace > 0.0 {
        (signal / var_trace) as f32
    } else {
        0.0
    }
}

struct Flatten<'a> {
    grads: &'a GradientsParams,
    out: Vec<f32>,
}

impl ModuleVisitor for Flatten<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let data = g.into_data().convert::<f32>();
            self.out
                .extend(data.as_slice::<f32>().expect("f32 gradients"));
        }
    }
}

/// `module`'s gradients in `grads`, every parameter that has one, in the module's order.
pub(crate) fn flat_gradients<M: Module>(module: &M, grads: &GradientsParams) -> Vec<f32> {
    let mut v = Flatten {
        grads,
        out: Vec::new(),
    };
    module.visit(&mut v);
    v.out
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_policy::burn::nn::{Linear, LinearConfig};
    use aprr_policy::burn::tensor::TensorData;

    /// Blocks (1, 0) and (3, 0): sum (4, 0), mean (2, 0), spread 1 + 1 = 2, times 2 / 1 = 4;
    /// 16 / 4 = 4. Blocks that cancel, (1, 1) and (-1, -1): 0.
    #[test]
    fn the_ratio_is_hand_computed() {
        assert!((signal_to_noise(&[vec![1.0, 0.0], vec![3.0, 0.0]]) - 4.0).abs() < 1e-6);
        assert_eq!(signal_to_noise(&[vec![1.0, 1.0], vec![-1.0, -1.0]]), 0.0);
        assert_eq!(signal_to_noise(&[vec![1.0, 1.0]]), 0.0);
        assert_eq!(signal_to_noise(&[]), 0.0);
    }

    /// A 2 -> 1 linear layer, loss sum(W x + b) at x = (3, 4): dW = (3, 4), db = 1.
    #[test]
    fn gradients_flatten_in_the_modules_order() {
        let device = Device::flex().autodiff();
        let layer: Linear = LinearConfig::new(2, 1).init(&device);
        let x = Tensor::<2>::from_data(TensorData::new(vec![3.0f32, 4.0], [1, 2]), &device);
        let grads = GradientsParams::from_grads(layer.forward(x).sum().backward(), &layer);
        assert_eq!(flat_gradients(&layer, &grads), [3.0, 4.0, 1.0]);
    }
}

//! PPO's global-norm gradient clipping (burn's own clipping is per tensor): all gradients are
//! scaled by `min(1, max_norm / ||g||)`, with `||g||` the L2 norm over every parameter.

use aprr_policy::burn::module::{Module, ModuleVisitor, Param};
use aprr_policy::burn::optim::GradientsParams;
use aprr_policy::burn::prelude::*;

struct SquaredNorm<'a> {
    grads: &'a GradientsParams,
    total: f64,
}

impl ModuleVisitor for SquaredNorm<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            self.total += g.square().sum().into_scalar::<f32>() as f64;
        }
    }
}

struct Scale<'a> {
    grads: &'a mut GradientsParams,
    factor: f32,
}

impl ModuleVisitor for Scale<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads.register(param.id, g.mul_scalar(self.factor));
        }
    }
}

/// The L2 norm of all of `module`'s gradients in `grads`.
pub fn global_norm<M: Module>(module: &M, grads: &GradientsParams) -> f32 {
    let mut v = SquaredNorm { grads, total: 0.0 };
    module.visit(&mut v);
    v.total.sqrt() as f32
}

/// Scales `grads` so their global norm is at most `max_norm`; returns the norm before clipping.
pub fn clip_global_norm<M: Module>(module: &M, grads: &mut GradientsParams, max_norm: f32) -> f32 {
    let norm = global_norm(module, grads);
    if norm > max_norm && norm > 0.0 {
        let mut s = Scale {
            grads,
            factor: max_norm / norm,
        };
        module.visit(&mut s);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_policy::burn::nn::{Linear, LinearConfig};
    use aprr_policy::burn::tensor::TensorData;

    /// A 2 -> 1 linear layer; loss = sum(W x + b) with x = [3, 4] gives dW = [3, 4], db = 1:
    /// norm sqrt(9 + 16 + 1) = sqrt(26).
    fn grads() -> (Linear, GradientsParams) {
        let device = Device::flex().autodiff();
        let layer: Linear = LinearConfig::new(2, 1).init(&device);
        let x = Tensor::<2>::from_data(TensorData::new(vec![3.0f32, 4.0], [1, 2]), &device);
        let g = layer.forward(x).sum().backward();
        let grads = GradientsParams::from_grads(g, &layer);
        (layer, grads)
    }

    #[test]
    fn norm_over_all_parameters() {
        let (layer, grads) = grads();
        assert!((global_norm(&layer, &grads) - 26f32.sqrt()).abs() < 1e-5);
    }

    #[test]
    fn clipping_scales_every_gradient_to_the_max_norm() {
        let (layer, mut grads) = grads();
        let before = clip_global_norm(&layer, &mut grads, 1.0);
        assert!((before - 26f32.sqrt()).abs() < 1e-5);
        assert!((global_norm(&layer, &grads) - 1.0).abs() < 1e-5);
        let w: Vec<f32> = grads
            .get::<2>(layer.weight.id)
            .unwrap()
            .into_data()
            .convert::<f32>()
            .try_to_vec()
            .unwrap();
        let s = 1.0 / 26f32.sqrt();
        assert!(
            (w[0] - 3.0 * s).abs() < 1e-5 && (w[1] - 4.0 * s).abs() < 1e-5,
            "{w:?}"
        );
    }

    #[test]
    fn small_gradients_are_left_alone() {
        let (layer, mut grads) = grads();
        clip_global_norm(&layer, &mut grads, 100.0);
        assert!((global_norm(&layer, &grads) - 26f32.sqrt()).abs() < 1e-5);
    }
}

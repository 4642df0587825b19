//! A pull of lambda towards its initial value in stage 2 (ours, `aprr.lambda_prior_coef`; the
//! paper trains the Decision Net by PPO alone). The penalty is the KL divergence from
//! Bernoulli(lambda0) to Bernoulli(lambda), lambda0 = sigmoid(`decision.lambda_bias`):
//! `lambda0 ln(lambda0 / lambda) + (1 - lambda0) ln((1 - lambda0) / (1 - lambda))`, the binary
//! cross-entropy of lambda against lambda0 less its minimum. Its gradient with respect to
//! lambda's logit is `lambda - lambda0`, which does not fade at 0 or 1 (PPO's own gradient there
//! fades with `lambda (1 - lambda)`), so a drift of lambda to either end that the advantages do
//! not keep paying for is pulled back.

use aprr_policy::burn::prelude::*;
use aprr_policy::burn::tensor::activation::log_sigmoid;

/// The mean over a batch of the KL from Bernoulli(`lambda0`) to Bernoulli(sigmoid(`logits`)),
/// `logits [b]`, `lambda0` in (0, 1); a scalar `[1]`.
pub(crate) fn lambda_prior_kl(logits: Tensor<1>, lambda0: f32) -> Tensor<1> {
    let log_lambda = log_sigmoid(logits.clone());
    let log_rest = log_sigmoid(logits.neg());
    let (p, q) = (lambda0, 1.0 - lambda0);
    let constant = p * p.ln() + q * q.ln();
    ((log_lambda * p + log_rest * q).neg() + constant).mean()
}

/// sigmoid of a scalar: lambda0 from `decision.lambda_bias`.
pub(crate) fn sigmoid_of(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

#[cfg(test)]
mod tests {
    use super::*;
    use aprr_policy::{float_tensor, to_vec};

    /// By hand, lambda0 = sigmoid(-2) = 0.1192029: at logit 0 (lambda 0.5) the KL is
    /// 0.1192029 ln(0.1192029 / 0.5) + 0.8807971 ln(0.8807971 / 0.5) = 0.3278133, at logit -4
    /// (lambda 0.0179862) 0.1296278; their mean 0.2287205. The gradient of the mean with respect
    /// to each logit is (lambda - lambda0) / 2: 0.1903985 and -0.0506084.
    #[test]
    fn the_prior_kl_and_its_gradient_are_hand_computed() {
        let device = Device::flex().autodiff();
        let logits = float_tensor(&[0.0, -4.0], [2], &device).require_grad();
        let kl = lambda_prior_kl(logits.clone(), sigmoid_of(-2.0));
        let value = to_vec(kl.clone())[0];
        assert!((value - 0.228_720_5).abs() < 1e-5, "{value}");
        let grads = kl.backward();
        let g = to_vec(logits.grad(&grads).unwrap());
        assert!((g[0] - 0.190_398_5).abs() < 1e-5, "{g:?}");
        assert!((g[1] + 0.050_608_4).abs() < 1e-5, "{g:?}");
    }

    #[test]
    fn the_prior_kl_is_zero_at_the_prior() {
        let device = Device::flex();
        let kl = lambda_prior_kl(float_tensor(&[-2.0, -2.0], [2], &device), sigmoid_of(-2.0));
        assert!(to_vec(kl)[0].abs() < 1e-6);
    }
}

//! One line of a run's `metrics.jsonl`: the diagnostics of one update. The phase that ran fills
//! its own fields from its named statistics (`PpoStats`, `ImitationStats`, `StopHeadStats`);
//! the others stay 0.

use serde::{Deserialize, Serialize};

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
    /// APRR stage 2: mean lambda over the rollout's steps (a collapse to 0 or 1 shows here).
    #[serde(default)]
    pub lambda_mean: f32,
    /// APRR stage 2: lambda's standard deviation over the rollout's steps.
    #[serde(default)]
    pub lambda_std: f32,
    /// APRR stage 2: share of the rollout's steps whose action differs from Rule*'s choice.
    #[serde(default)]
    pub overrule_share: f32,
    /// APRR stage 2: the mean per sample of PPO's surrogate gradient with respect to a shift of
    /// lambda's logit shared by every sample, at the rollout's policy (`lambda_gradient.rs`;
    /// positive: the advantages pay for a larger lambda).
    #[serde(default)]
    pub lambda_grad: f32,
    /// APRR stage 2: `lambda_grad` over its standard error over blocks of 32 steps of one
    /// environment (|z| below about 2: the rollout cannot tell the direction from noise).
    #[serde(default)]
    pub lambda_grad_z: f32,
    /// APRR stage 2: share of the rollout's steps where A_rl and A_rule give the executed action
    /// probabilities more than 0.05 apart (the only steps where lambda's gradient is not 0).
    #[serde(default)]
    pub lambda_active: f32,
    /// APRR stage 2: the z of PPO's gradient along a state-dependent shift of lambda's logit,
    /// proportional to the agent's visit frequency F at its cell (standardised over the
    /// rollout; positive: the advantages pay for more lambda where the robot has been often).
    /// 0 without F and D.
    #[serde(default)]
    pub lambda_grad_z_visits: f32,
    /// APRR stage 2: the same along the path density D at the agent's cell.
    #[serde(default)]
    pub lambda_grad_z_density: f32,
    /// APRR stage 2: the same along the episode's progress (later steps).
    #[serde(default)]
    pub lambda_grad_z_progress: f32,
    /// APRR stage 2: the squared norm of PPO's surrogate gradient on the Decision Net's weights
    /// over the trace of its variance across blocks of 32 steps (`gradient_snr.rs`): about 1
    /// when the gradient is noise in every direction, well above 1 with a signal.
    #[serde(default)]
    pub decision_grad_snr: f32,
}

/// A float of `metrics.jsonl`, where serde_json writes NaN as `null`.
fn f32_or_nan<'de, D: serde::Deserializer<'de>>(d: D) -> Result<f32, D::Error> {
    Ok(Option::<f32>::deserialize(d)?.unwrap_or(f32::NAN))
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

//! The critic's warm-up before PPO (ours, `ppo.critic_warmup_updates`): the rollouts are PPO's
//! (the same distribution, `ppo.stop_by_head` included), but the update regresses the critic
//! head alone on the returns, from the detached LSTM states, so the actor, the trunk and the
//! STOP head stay as they were. A warm-started actor then meets advantages from a critic that
//! knows its values, not from one initialised at random (or trained on another policy's
//! returns, as cloning's is).

use crate::ppo::ppo_distribution;
use crate::trainer::Trainer;
use crate::training_phase::TrainingPhase;
use crate::update_metrics::UpdateMetrics;
use crate::vec_env::VecEnv;

/// The critic head on the returns, the actor frozen.
pub(crate) struct CriticWarmup;

impl<E: VecEnv> TrainingPhase<E> for CriticWarmup {
    fn name(&self) -> &'static str {
        "critic-warmup"
    }

    fn distribution(&self, t: &Trainer<E>, probs: [f32; 4], stop: Option<f32>) -> [f32; 4] {
        ppo_distribution(t, probs, stop)
    }

    fn learn(
        &self,
        t: &mut Trainer<E>,
        _advantages: &[f32],
        returns: &[f32],
        m: &mut UpdateMetrics,
    ) {
        let value_coef = t.config.ppo.value_coef;
        let [value_loss, grad_norm] = t.epochs(|t, envs| {
            let (hidden, index) = t.hidden_sequences(envs);
            let (loss, value) = t.critic_loss(hidden, &index, returns);
            let norm = t.gradient_step(loss * value_coef);
            [value, norm]
        });
        m.value_loss = value_loss;
        m.grad_norm = grad_norm;
    }
}

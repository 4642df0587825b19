//! Rollout storage: `T` steps of `N` environments, time-major (`index = step * N + env`), and the
//! recurrent state the rollout started from.

use aprr_policy::{NetConfig, ObsBatch};

/// One rollout.
#[derive(Clone, Debug, Default)]
pub struct Rollout {
    /// Steps (T).
    pub steps: usize,
    /// Environments (N).
    pub envs: usize,
    /// Observations `[T * N]`.
    pub obs: ObsBatch,
    /// 0 where the observation starts an episode (the LSTM state is zeroed first), else 1.
    pub keep: Vec<f32>,
    /// Actions taken `[T * N]` (indices of `Action::ALL`).
    pub actions: Vec<i64>,
    /// Log-probabilities of the actions under the rollout policy.
    pub logp: Vec<f32>,
    /// Values of the observations.
    pub values: Vec<f32>,
    /// Rewards of the actions.
    pub rewards: Vec<f32>,
    /// 1 where the episode ended with the action.
    pub dones: Vec<f32>,
    /// STOP-head training: 1 where a STOP at the observation would succeed, else 0.
    pub stop_success: Vec<f32>,
    /// STOP-head training: the head's success probability at the observation, before this
    /// rollout's update.
    pub stop_prob: Vec<f32>,
    /// LSTM hidden state before step 0, `[N * hidden]`.
    pub h0: Vec<f32>,
    /// LSTM cell state before step 0, `[N * hidden]`.
    pub c0: Vec<f32>,
}

impl Rollout {
    /// Empties the storage for a new rollout of `steps` x `envs` starting from `(h0, c0)`.
    pub fn start(&mut self, steps: usize, envs: usize, h0: Vec<f32>, c0: Vec<f32>) {
        self.steps = steps;
        self.envs = envs;
        self.obs = ObsBatch::empty();
        for v in [
            &mut self.keep,
            &mut self.logp,
            &mut self.values,
            &mut self.rewards,
            &mut self.dones,
            &mut self.stop_success,
            &mut self.stop_prob,
        ] {
            v.clear();
        }
        self.actions.clear();
        self.h0 = h0;
        self.c0 = c0;
    }

    /// The observations, keeps and indices of the environments `envs` (all steps, time-major
    /// over the subset).
    pub fn subset(&self, config: &NetConfig, envs: &[usize]) -> (ObsBatch, Vec<usize>) {
        let mut obs = ObsBatch::zeros(config, self.steps * envs.len());
        let mut index = Vec::with_capacity(self.steps * envs.len());
        for s in 0..self.steps {
            for (j, &e) in envs.iter().enumerate() {
                let k = s * self.envs + e;
                obs.copy_slot(s * envs.len() + j, &self.obs, k);
                index.push(k);
            }
        }
        (obs, index)
    }
}

/// `values[index[i]]` for each `i`.
pub fn gather<T: Copy>(values: &[T], index: &[usize]) -> Vec<T> {
    index.iter().map(|&k| values[k]).collect()
}

/// `1 - Var(returns - values) / Var(returns)` (1: the critic explains the returns; 0: no better
/// than their mean).
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f32 {
    let var = |x: &mut dyn Iterator<Item = f32>| {
        let v: Vec<f32> = x.collect();
        let m = v.iter().sum::<f32>() / v.len() as f32;
        v.iter().map(|a| (a - m).powi(2)).sum::<f32>() / v.len() as f32
    };
    let vr = var(&mut returns.iter().copied());
    if vr == 0.0 {
        return f32::NAN;
    }
    1.0 - var(&mut returns.iter().zip(values).map(|(r, v)| r - v)) / vr
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explained_variance_of_perfect_and_constant_critics() {
        let r = [1.0, 2.0, 3.0, 4.0];
        assert!((explained_variance(&r, &r) - 1.0).abs() < 1e-6);
        assert!(explained_variance(&[2.5; 4], &r).abs() < 1e-6);
    }

    #[test]
    fn subset_is_time_major_over_the_chosen_envs() {
        let config = NetConfig::default();
        let mut r = Rollout::default();
        r.start(2, 3, vec![], vec![]);
        let mut obs = ObsBatch::zeros(&config, 6);
        obs.object = vec![0, 1, 2, 10, 11, 12];
        r.obs = obs;
        let (sub, index) = r.subset(&config, &[2, 0]);
        assert_eq!(index, vec![2, 0, 5, 3]);
        assert_eq!(sub.object, vec![2, 0, 12, 10]);
    }
}

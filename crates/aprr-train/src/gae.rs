//! Generalised advantage estimation (Schulman et al. 2016), as CleanRL's `ppo_atari_lstm.py`.

/// Advantages and returns of a rollout of `t` steps of `n` environments, time-major
/// (`index = step * n + env`). `dones[k]` is 1 when the episode ended with the action at `k`
/// (its successor is a new episode's first observation); `last_values [n]` are the values of the
/// observations after the rollout.
pub fn compute_gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[f32],
    last_values: &[f32],
    gamma: f32,
    lambda: f32,
) -> (Vec<f32>, Vec<f32>) {
    let n = last_values.len();
    let t = rewards.len() / n;
    let mut adv = vec![0.0f32; t * n];
    for (e, &bootstrap) in last_values.iter().enumerate() {
        let mut last = 0.0f32;
        for s in (0..t).rev() {
            let k = s * n + e;
            let next_value = if s + 1 == t { bootstrap } else { values[k + n] };
            let not_done = 1.0 - dones[k];
            let delta = rewards[k] + gamma * next_value * not_done - values[k];
            last = delta + gamma * lambda * not_done * last;
            adv[k] = last;
        }
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &[f32], b: &[f32]) {
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() < 1e-5, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn one_env_by_hand() {
        // gamma 0.5, lambda 0.5; rewards 1, 2, 3; values 0.5, 1, 1.5; bootstrap 2.
        // deltas: 1 + 0.5*1 - 0.5 = 1; 2 + 0.5*1.5 - 1 = 1.75; 3 + 0.5*2 - 1.5 = 2.5
        // adv: a2 = 2.5; a1 = 1.75 + 0.25*2.5 = 2.375; a0 = 1 + 0.25*2.375 = 1.59375
        let (adv, ret) = compute_gae(
            &[1.0, 2.0, 3.0],
            &[0.5, 1.0, 1.5],
            &[0.0; 3],
            &[2.0],
            0.5,
            0.5,
        );
        close(&adv, &[1.59375, 2.375, 2.5]);
        close(&ret, &[2.09375, 3.375, 4.0]);
    }

    #[test]
    fn episode_ends_cut_the_bootstrap() {
        // Done after step 1: step 1's delta is r - v; step 0 still bootstraps from step 1.
        // deltas: 1 + 0.5*1 - 0.5 = 1; 2 - 1 = 1; 3 + 0.5*2 - 1.5 = 2.5
        // adv: a2 = 2.5; a1 = 1; a0 = 1 + 0.25*1 = 1.25
        let (adv, _) = compute_gae(
            &[1.0, 2.0, 3.0],
            &[0.5, 1.0, 1.5],
            &[0.0, 1.0, 0.0],
            &[2.0],
            0.5,
            0.5,
        );
        close(&adv, &[1.25, 1.0, 2.5]);
    }

    #[test]
    fn environments_are_independent_in_time_major_order() {
        // Two envs, two steps, gamma 1, lambda 1: advantages are reward-to-go + bootstrap - value.
        let rewards = [1.0, 10.0, 2.0, 20.0];
        let values = [0.0; 4];
        let (adv, _) = compute_gae(&rewards, &values, &[0.0; 4], &[5.0, 50.0], 1.0, 1.0);
        close(&adv, &[8.0, 80.0, 7.0, 70.0]);
    }
}

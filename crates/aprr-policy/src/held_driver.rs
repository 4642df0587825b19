//! A driver held over a stretch of steps (ours, an experiment: `decision.hold_steps` = K > 1):
//! at every K-th step of an episode one draw with probability lambda makes the Category Net the
//! driver of the next K steps, else the Rule Model, and each step's action is sampled from the
//! driver's distribution alone. In marginal a step's action follows A_final = lambda A_rl +
//! (1 - lambda) A_rule (Eq. 5) at the draw's lambda, but each choice of the Decision Net moves
//! the return over K steps. Stage 2's trainer and the APRR agent draw with this one rule.

use crate::net_config::ACTIONS;
use rand::Rng;

/// Who drives the current stretch of one episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct HeldDriver {
    /// The Category Net drives (else the Rule Model).
    pub rl: bool,
}

impl HeldDriver {
    /// At step `step` of the episode (0 first) with stretches of `hold` steps: draws the driver
    /// anew, the Category Net with probability `lambda`, where a stretch starts; returns whether
    /// this step drew.
    pub fn step(&mut self, hold: u32, step: usize, lambda: f32, rng: &mut impl Rng) -> bool {
        let draw = step.is_multiple_of(hold.max(1) as usize);
        if draw {
            self.rl = rng.random::<f32>() < lambda;
        }
        draw
    }

    /// The driver's action distribution.
    pub fn distribution<'a>(
        &self,
        a_rl: &'a [f32; ACTIONS],
        a_rule: &'a [f32; ACTIONS],
    ) -> &'a [f32; ACTIONS] {
        if self.rl { a_rl } else { a_rule }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Stretches of 3 steps: the driver changes only at steps 0, 3, 6, ...; lambda 1 always
    /// draws the Category Net and lambda 0 the Rule Model; at lambda 0.5 both come up.
    #[test]
    fn the_driver_is_drawn_at_the_start_of_each_stretch_alone() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let (a_rl, a_rule) = ([1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]);
        let mut d = HeldDriver::default();
        let mut seen = Vec::new();
        for step in 0..300 {
            let draw = d.step(3, step, 0.5, &mut rng);
            assert_eq!(draw, step % 3 == 0);
            seen.push(d.rl);
        }
        for stretch in seen.chunks(3) {
            assert!(stretch.iter().all(|&r| r == stretch[0]), "{stretch:?}");
        }
        let rl = seen.iter().filter(|&&r| r).count();
        assert!((90..=210).contains(&rl), "{rl} of 300");
        for (lambda, want) in [(1.0, true), (0.0, false)] {
            for step in 0..9 {
                d.step(3, step, lambda, &mut rng);
                assert_eq!(d.rl, want);
            }
            let p = if want { &a_rl } else { &a_rule };
            assert_eq!(d.distribution(&a_rl, &a_rule), p);
        }
    }
}

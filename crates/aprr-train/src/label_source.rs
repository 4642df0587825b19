//! What a task can tell the trainer besides rewards: an expert's action (imitation) and where a
//! STOP would succeed (STOP-head training). Both are training labels only; a task that has
//! neither keeps the defaults.

use aprr_types::Action;

/// Training labels of a [`VecEnv`](crate::VecEnv)'s current observations.
pub trait LabelSource {
    /// The expert's action for every environment's current observation, or `false` when the
    /// task has no expert.
    fn expert_actions(&self, out: &mut [Action]) -> bool {
        let _ = out;
        false
    }

    /// Per environment, whether a STOP at its current observation would succeed (the
    /// simulator's privileged check), or `false` when the task cannot tell.
    fn stop_successes(&self, out: &mut [bool]) -> bool {
        let _ = out;
        false
    }

    /// Stops running the expert (imitation is over; it only costs time from here on).
    fn release_expert(&mut self) {}
}

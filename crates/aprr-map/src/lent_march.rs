//! A planner's last march lent to another planner of the same map: the fast-marching solver,
//! paused where the lender's plan stopped at the agent, and the inputs it marched from. A
//! planner whose solve has the same inputs and a larger margin goes on from it
//! ([`FastMarching::resume_beyond`]) instead of marching again from the goal cells: APRR's policy
//! fields often ask, in the same step, for the march its Rule Model just ran to the frontier.

use crate::solve_inputs::SolveInputs;
use aprr_grid::FastMarching;

/// A lent march ([`Planner::lend_march`](crate::Planner::lend_march)); give it back with
/// [`Planner::take_back_march`](crate::Planner::take_back_march) so the lender keeps its buffers.
#[derive(Clone, Debug, Default)]
pub struct LentMarch {
    /// The solver, paused after the march of `inputs`.
    pub(crate) fmm: FastMarching,
    /// What it marched from.
    pub(crate) inputs: SolveInputs,
}

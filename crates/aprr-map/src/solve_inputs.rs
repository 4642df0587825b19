//! What a planner's distance field was solved from: the march is a pure function of these
//! inputs, so a plan whose inputs equal the last solve's reuses its field (a turn in place that
//! saw nothing new), and a lent march of equal inputs can go on ([`crate::LentMarch`]).

use aprr_grid::Seed;

/// The inputs of a fast-marching solve.
#[derive(Clone, Debug, Default)]
pub(crate) struct SolveInputs {
    /// The planner's field holds the field of these inputs.
    pub(crate) valid: bool,
    /// The planner's own solver holds the march of these inputs, paused at the agent (false
    /// when the field came from a lent march).
    pub(crate) marched: bool,
    /// The window's rows and columns, and the cell size's bits.
    pub(crate) dims: (usize, usize, u32),
    /// The passable cells of the window.
    pub(crate) passable: Vec<bool>,
    /// The seeds, in order.
    pub(crate) seeds: Vec<Seed>,
    /// The agent's window cell, where the march stops (plus the margin).
    pub(crate) agent: usize,
}

impl SolveInputs {
    /// Whether these are valid inputs equal to the given ones.
    pub(crate) fn matches(
        &self,
        dims: (usize, usize, u32),
        passable: &[bool],
        seeds: &[Seed],
        agent: usize,
    ) -> bool {
        self.valid
            && self.dims == dims
            && self.agent == agent
            && self.seeds == seeds
            && self.passable == passable
    }

    /// Records the inputs of a field just solved, by the planner's own march (`marched`) or
    /// by going on with a lent one.
    pub(crate) fn record(
        &mut self,
        dims: (usize, usize, u32),
        passable: &[bool],
        seeds: &[Seed],
        agent: usize,
        marched: bool,
    ) {
        self.valid = true;
        self.marched = marched;
        self.dims = dims;
        self.agent = agent;
        self.passable.clear();
        self.passable.extend_from_slice(passable);
        self.seeds.clear();
        self.seeds.extend_from_slice(seeds);
    }
}

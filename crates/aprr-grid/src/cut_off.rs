//! A cheap proof that a cell is cut off from every seed: a breadth-first search over the passable
//! cells (4-connected, as fast marching spreads) from the cell, within a budget of cells. When
//! the search runs out of cells without meeting a seed, a march from the seeds would never reach
//! the cell, and it would have marched the seeds' whole region to find that out. The planner's
//! case: an agent boxed in by its dilated obstacles, whose pocket is small beside the region of
//! its goals.

use crate::grid::GridGeometry;

/// The search's working buffers, reused between calls.
#[derive(Clone, Debug, Default)]
pub struct CutOffCheck {
    /// Per cell: a seed of the current call (all false between calls).
    is_seed: Vec<bool>,
    /// Per cell: reached by the current search (all false between calls).
    reached: Vec<bool>,
    /// Cells reached, in the order reached: the search's queue, and the list to clear.
    queue: Vec<u32>,
}

impl CutOffCheck {
    /// A check with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Sizes the buffers for grids of up to `cells` cells and searches of up to `budget` cells,
    /// so later calls allocate nothing.
    pub fn reserve(&mut self, cells: usize, budget: usize) {
        for v in [&mut self.is_seed, &mut self.reached] {
            v.reserve(cells.saturating_sub(v.len()));
        }
        self.queue
            .reserve((budget + 4).saturating_sub(self.queue.len()));
    }

    /// True when `start` is provably cut off from all `seeds` (cell indices of `g`) through the
    /// cells where `passable` is true: the search from `start` ran out of cells, at most
    /// `budget` of them, without meeting a seed. False when it met a seed or reached `budget`
    /// cells first (not known). Seeds on impassable cells count for nothing (a march ignores
    /// them); an impassable `start` is cut off.
    pub fn cut_off(
        &mut self,
        g: &GridGeometry,
        passable: &[bool],
        seeds: impl Iterator<Item = usize> + Clone,
        start: usize,
        budget: usize,
    ) -> bool {
        if !passable[start] {
            return true;
        }
        self.is_seed.resize(g.len(), false);
        self.reached.resize(g.len(), false);
        for s in seeds.clone() {
            self.is_seed[s] = true;
        }
        let answer = self.search(g, passable, start, budget);
        for s in seeds {
            self.is_seed[s] = false;
        }
        for &k in &self.queue {
            self.reached[k as usize] = false;
        }
        self.queue.clear();
        answer
    }

    /// The search proper; leaves the cells it reached in `queue`.
    fn search(&mut self, g: &GridGeometry, passable: &[bool], start: usize, budget: usize) -> bool {
        self.queue.clear();
        self.queue.push(start as u32);
        self.reached[start] = true;
        let mut next = 0;
        while let Some(&k) = self.queue.get(next) {
            let k = k as usize;
            if self.is_seed[k] {
                return false;
            }
            if self.queue.len() > budget {
                return false;
            }
            next += 1;
            for n in g.neighbors4(k) {
                if passable[n] && !self.reached[n] {
                    self.reached[n] = true;
                    self.queue.push(n as u32);
                }
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fast_marching::{FastMarching, Seed};
    use glam::Vec2;

    fn geometry(rows: usize, cols: usize) -> GridGeometry {
        GridGeometry {
            origin: Vec2::ZERO,
            cell: 0.05,
            rows,
            cols,
        }
    }

    /// A 20 x 20 grid with a closed wall ring around (5..=9, 5..=9), and a gap in it when `open`.
    fn boxed(open: bool) -> Vec<bool> {
        let mut passable = vec![true; 400];
        for i in 4..=10 {
            for k in [4 * 20 + i, 10 * 20 + i, i * 20 + 4, i * 20 + 10] {
                passable[k] = false;
            }
        }
        if open {
            passable[7 * 20 + 10] = true;
        }
        passable
    }

    /// What a march from `seeds` says: is `start` unreached?
    fn march_says_unreached(
        g: &GridGeometry,
        passable: &[bool],
        seeds: &[usize],
        start: usize,
    ) -> bool {
        let seeds: Vec<Seed> = seeds
            .iter()
            .map(|&cell| Seed {
                cell,
                distance: 0.0,
            })
            .collect();
        let mut d = Vec::new();
        FastMarching::new().solve(g, passable, &seeds, f32::INFINITY, &mut d);
        !d[start].is_finite()
    }

    #[test]
    fn a_boxed_in_cell_is_cut_off_and_an_open_box_is_not_as_the_march_agrees() {
        let g = geometry(20, 20);
        let inside = 7 * 20 + 7;
        let seeds = [0usize, 19 * 20 + 19];
        let mut check = CutOffCheck::new();
        for open in [false, true] {
            let passable = boxed(open);
            let cut = check.cut_off(&g, &passable, seeds.iter().copied(), inside, 1000);
            assert_eq!(cut, !open);
            assert_eq!(cut, march_says_unreached(&g, &passable, &seeds, inside));
            // The buffers are all false again: a second call answers the same.
            assert_eq!(
                check.cut_off(&g, &passable, seeds.iter().copied(), inside, 1000),
                cut
            );
        }
    }

    #[test]
    fn a_budget_too_small_or_a_seed_inside_means_not_cut_off() {
        let g = geometry(20, 20);
        let passable = boxed(false);
        let inside = 7 * 20 + 7;
        let mut check = CutOffCheck::new();
        // The box holds 25 cells: a budget of 10 gives up, not knowing.
        assert!(!check.cut_off(&g, &passable, [0usize].into_iter(), inside, 10));
        assert!(check.cut_off(&g, &passable, [0usize].into_iter(), inside, 25));
        // A seed inside the box, or at the start itself, is met.
        assert!(!check.cut_off(&g, &passable, [6 * 20 + 8].into_iter(), inside, 1000));
        assert!(!check.cut_off(&g, &passable, [inside].into_iter(), inside, 1000));
        // A seed on a wall cell counts for nothing; a start on a wall is cut off.
        assert!(check.cut_off(&g, &passable, [4 * 20 + 7].into_iter(), inside, 1000));
        assert!(check.cut_off(&g, &passable, [0usize].into_iter(), 4 * 20 + 4, 1000));
    }
}

//! Fast marching (second-order upwind eikonal solver, Sethian 1996) on a regular grid: the
//! distance (m) from seed cells through passable cells, with reusable working buffers so that
//! repeated solves allocate nothing once warmed up.

use crate::grid::GridGeometry;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A seed: a cell index and its known distance (m). Seeded cells keep their value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seed {
    /// Flat cell index.
    pub cell: usize,
    /// Known distance at the cell (m).
    pub distance: f32,
}

/// A fast-marching solver with its working buffers.
#[derive(Debug, Default)]
pub struct FastMarching {
    heap: BinaryHeap<Reverse<(u32, u32)>>,
    frozen: Vec<bool>,
    seeded: Vec<bool>,
}

impl FastMarching {
    /// A solver with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Solves |grad u| = 1 from `seeds` over the cells where `passable` is true, writing metres
    /// into `distance` (`INFINITY` where unreached). Marching stops once the smallest open value
    /// exceeds `max_distance` (m), leaving farther cells at `INFINITY`.
    pub fn solve(
        &mut self,
        g: &GridGeometry,
        passable: &[bool],
        seeds: &[Seed],
        max_distance: f32,
        distance: &mut Vec<f32>,
    ) {
        self.run(g, passable, seeds, max_distance, None, distance);
    }

    /// As [`FastMarching::solve`], stopping as soon as `cell` is final: every cell nearer to the
    /// seeds than `cell` is final then too (the rest are left at `INFINITY`).
    pub fn solve_until(
        &mut self,
        g: &GridGeometry,
        passable: &[bool],
        seeds: &[Seed],
        cell: usize,
        distance: &mut Vec<f32>,
    ) {
        self.run(g, passable, seeds, f32::INFINITY, Some(cell), distance);
    }

    fn run(
        &mut self,
        g: &GridGeometry,
        passable: &[bool],
        seeds: &[Seed],
        max_distance: f32,
        stop_cell: Option<usize>,
        distance: &mut Vec<f32>,
    ) {
        let n = g.len();
        distance.clear();
        distance.resize(n, f32::INFINITY);
        self.frozen.clear();
        self.frozen.resize(n, false);
        self.seeded.clear();
        self.seeded.resize(n, false);
        self.heap.clear();
        for s in seeds {
            if s.cell < n && passable[s.cell] && s.distance < distance[s.cell] {
                distance[s.cell] = s.distance;
                self.seeded[s.cell] = true;
            }
        }
        for s in seeds {
            if s.cell < n && self.seeded[s.cell] {
                self.heap
                    .push(Reverse((distance[s.cell].to_bits(), s.cell as u32)));
            }
        }
        while let Some(Reverse((bits, i))) = self.heap.pop() {
            let i = i as usize;
            let d = f32::from_bits(bits);
            if self.frozen[i] || d > distance[i] {
                continue;
            }
            if d > max_distance {
                break;
            }
            self.frozen[i] = true;
            if stop_cell == Some(i) {
                break;
            }
            for j in g.neighbors4(i) {
                if self.frozen[j] || self.seeded[j] || !passable[j] {
                    continue;
                }
                let u = eikonal_update(g, distance, &self.frozen, j);
                if u < distance[j] {
                    distance[j] = u;
                    self.heap.push(Reverse((u.to_bits(), j as u32)));
                }
            }
        }
        // Cells left open by an early stop are not final: report them unreached.
        if max_distance.is_finite() || stop_cell.is_some() {
            for (d, &f) in distance.iter_mut().zip(&self.frozen) {
                if !f {
                    *d = f32::INFINITY;
                }
            }
        }
    }
}

/// The neighbours of a cell on both sides of one axis: `(next, the one beyond)`, each `None` when
/// outside the grid.
type AxisNeighbours = [(Option<usize>, Option<usize>); 2];

/// The upwind term of one axis at a cell: `(alpha, v, u1)` for `alpha (u - v)^2 / h^2`, from the
/// smaller frozen neighbour `u1` along the axis; second order (`alpha = 9/4`,
/// `v = (4 u1 - u2) / 3`) when the cell beyond it is frozen and no larger (Sethian's scheme).
fn axis_term(distance: &[f32], frozen: &[bool], sides: AxisNeighbours) -> Option<(f32, f32, f32)> {
    let val = |i: usize| {
        if frozen[i] {
            distance[i]
        } else {
            f32::INFINITY
        }
    };
    let mut best: Option<(f32, f32, f32)> = None;
    for (n1, n2) in sides {
        let Some(u1) = n1.map(val).filter(|u| u.is_finite()) else {
            continue;
        };
        let term = match n2.map(val) {
            Some(u2) if u2 <= u1 => (2.25, (4.0 * u1 - u2) / 3.0, u1),
            _ => (1.0, u1, u1),
        };
        if best.is_none_or(|b| u1 < b.2) {
            best = Some(term);
        }
    }
    best
}

/// Upwind solution of |grad u| = 1 at cell `j` from its frozen neighbours (second order where
/// the stencil allows, first order otherwise).
fn eikonal_update(g: &GridGeometry, distance: &[f32], frozen: &[bool], j: usize) -> f32 {
    let (r, c, w) = (j / g.cols, j % g.cols, g.cols);
    let x = axis_term(
        distance,
        frozen,
        [
            ((c > 0).then(|| j - 1), (c > 1).then(|| j - 2)),
            ((c + 1 < w).then_some(j + 1), (c + 2 < w).then_some(j + 2)),
        ],
    );
    let y = axis_term(
        distance,
        frozen,
        [
            ((r > 0).then(|| j - w), (r > 1).then(|| j - 2 * w)),
            (
                (r + 1 < g.rows).then_some(j + w),
                (r + 2 < g.rows).then_some(j + 2 * w),
            ),
        ],
    );
    let h = g.cell;
    let one_axis = |(a, v, _): (f32, f32, f32)| v + h / a.sqrt();
    match (x, y) {
        (Some(tx), Some(ty)) => {
            let a = tx.0 + ty.0;
            let b = -2.0 * (tx.0 * tx.1 + ty.0 * ty.1);
            let c = tx.0 * tx.1 * tx.1 + ty.0 * ty.1 * ty.1 - h * h;
            let disc = b * b - 4.0 * a * c;
            let u = if disc >= 0.0 {
                (-b + disc.sqrt()) / (2.0 * a)
            } else {
                f32::NEG_INFINITY
            };
            // Upwind: the solution must not be below either neighbour it was built from.
            if u >= tx.2 && u >= ty.2 {
                u
            } else {
                one_axis(tx).min(one_axis(ty))
            }
        }
        (Some(t), None) | (None, Some(t)) => one_axis(t),
        (None, None) => f32::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    #[test]
    fn straight_line_distances_are_exact_and_early_stop_leaves_far_cells_open() {
        let g = GridGeometry {
            origin: Vec2::ZERO,
            cell: 0.1,
            rows: 1,
            cols: 50,
        };
        let passable = vec![true; 50];
        let mut fm = FastMarching::new();
        let mut d = Vec::new();
        fm.solve(
            &g,
            &passable,
            &[Seed {
                cell: 0,
                distance: 0.0,
            }],
            f32::INFINITY,
            &mut d,
        );
        for (i, v) in d.iter().enumerate() {
            assert!((v - 0.1 * i as f32).abs() < 1e-4, "{i}: {v}");
        }
        fm.solve(
            &g,
            &passable,
            &[Seed {
                cell: 0,
                distance: 0.0,
            }],
            1.0,
            &mut d,
        );
        assert!(d[10].is_finite() && d[20].is_infinite());
    }

    #[test]
    fn impassable_cells_stay_unreached() {
        let g = GridGeometry {
            origin: Vec2::ZERO,
            cell: 1.0,
            rows: 1,
            cols: 5,
        };
        let passable = [true, true, false, true, true];
        let mut d = Vec::new();
        FastMarching::new().solve(
            &g,
            &passable,
            &[Seed {
                cell: 0,
                distance: 0.0,
            }],
            f32::INFINITY,
            &mut d,
        );
        assert!(d[1] == 1.0 && d[2].is_infinite() && d[4].is_infinite());
    }
}

//! Fast marching (second-order upwind eikonal solver, Sethian 1996) on a regular grid: the
//! distance (m) from seed cells through passable cells, with reusable working buffers so that
//! repeated solves allocate nothing once warmed up.
//!
//! The open set is an "untidy" bucket queue (Yatziv, Bartesaghi and Sapiro 2006) instead of a
//! heap: cells are frozen in order of their distance rounded down to a quarter cell, which makes
//! the march O(N) at an error well below the scheme's own (tests hold it to 2% of Euclidean).

use crate::grid::GridGeometry;

/// Buckets per cell of distance (bucket width h / 4).
const BUCKETS_PER_CELL: f32 = 4.0;
/// Ring of buckets: one update raises a distance by at most one cell (4 buckets), plus margin.
const RING: usize = 8;
/// The cell's distance is final.
const FROZEN: u8 = 1;
/// The cell is a seed: its value is given, updates never change it.
const SEEDED: u8 = 2;
/// The cell cannot be entered.
const BLOCKED: u8 = 4;
/// Blocked cells around the grid in the march's padded copy.
const PAD: usize = 2;

/// A seed: a cell index and its known distance (m). Seeded cells keep their value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Seed {
    /// Flat cell index.
    pub cell: usize,
    /// Known distance at the cell (m).
    pub distance: f32,
}

/// A fast-marching solver with its working buffers.
#[derive(Clone, Debug, Default)]
pub struct FastMarching {
    /// Ring of buckets of open cells.
    buckets: Vec<Vec<u32>>,
    /// Seed indices sorted by distance.
    order: Vec<u32>,
    /// Final distances on the padded grid, `INFINITY` until a cell is frozen.
    known: Vec<f32>,
    /// Per padded cell: [`FROZEN`], [`SEEDED`], [`BLOCKED`] bits.
    state: Vec<u8>,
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
        self.run(
            g,
            passable,
            seeds,
            f32::INFINITY,
            Some((cell, 0.0)),
            distance,
        );
    }

    /// As [`FastMarching::solve_until`], marching on until `margin` metres beyond `cell`'s
    /// distance, so every cell up to that distance is final too (the cells as far as `cell` are
    /// among them, which [`solve_until`](Self::solve_until) may leave open).
    pub fn solve_until_beyond(
        &mut self,
        g: &GridGeometry,
        passable: &[bool],
        seeds: &[Seed],
        cell: usize,
        margin: f32,
        distance: &mut Vec<f32>,
    ) {
        self.run(
            g,
            passable,
            seeds,
            f32::INFINITY,
            Some((cell, margin)),
            distance,
        );
    }

    /// Cells of the padded copy of a `rows x cols` grid (the size `distance` reaches during a
    /// solve).
    pub fn padded_len(rows: usize, cols: usize) -> usize {
        (rows + 2 * PAD) * (cols + 2 * PAD)
    }

    /// Reserves buffers for grids of up to `rows x cols` cells, so later solves allocate nothing
    /// (the `distance` buffer passed to a solve needs [`FastMarching::padded_len`] too).
    pub fn reserve(&mut self, rows: usize, cols: usize) {
        let cells = rows * cols;
        let padded = Self::padded_len(rows, cols);
        self.known.reserve(padded.saturating_sub(self.known.len()));
        self.state.reserve(padded.saturating_sub(self.state.len()));
        self.order.reserve(cells.saturating_sub(self.order.len()));
        self.buckets.resize_with(RING, Vec::new);
        // Capacity, not headroom: an early-stopped march leaves entries in the buckets.
        for b in &mut self.buckets {
            b.reserve((cells / RING).saturating_sub(b.len()));
        }
    }

    fn run(
        &mut self,
        g: &GridGeometry,
        passable: &[bool],
        seeds: &[Seed],
        max_distance: f32,
        stop_cell: Option<(usize, f32)>,
        distance: &mut Vec<f32>,
    ) {
        // The march runs on a copy of the grid padded by two blocked cells on every side, so the
        // inner loop reads neighbours (and the second-order cells beyond them) without bounds
        // checks.
        let n = g.len();
        let pc = g.cols + 2 * PAD;
        let pad = |k: usize| (k / g.cols + PAD) * pc + k % g.cols + PAD;
        let pn = (g.rows + 2 * PAD) * pc;
        self.known.clear();
        self.known.resize(pn, f32::INFINITY);
        self.state.clear();
        self.state.resize(pn, BLOCKED);
        for r in 0..g.rows {
            let row = &passable[r * g.cols..(r + 1) * g.cols];
            let out = &mut self.state[(r + PAD) * pc + PAD..(r + PAD) * pc + PAD + g.cols];
            for (s, &p) in out.iter_mut().zip(row) {
                *s = if p { 0 } else { BLOCKED };
            }
        }
        // `distance` holds the tentative values (padded) during the march.
        distance.clear();
        distance.resize(pn, f32::INFINITY);
        for s in seeds {
            if s.cell < n && passable[s.cell] && s.distance < distance[pad(s.cell)] {
                distance[pad(s.cell)] = s.distance;
                self.state[pad(s.cell)] |= SEEDED;
            }
        }
        self.order.clear();
        self.order.extend(
            seeds
                .iter()
                .filter(|s| s.cell < n && self.state[pad(s.cell)] & SEEDED != 0)
                .map(|s| pad(s.cell) as u32),
        );
        self.order.sort_unstable_by(|&a, &b| {
            distance[a as usize]
                .total_cmp(&distance[b as usize])
                .then(a.cmp(&b))
        });
        self.order.dedup();
        self.march(
            g.cell,
            pc,
            max_distance,
            stop_cell.map(|(k, m)| (pad(k), m)),
            distance,
        );
        // Only frozen values are final: cells left open (early stop) are reported unreached.
        for r in 0..g.rows {
            let src = &self.known[(r + PAD) * pc + PAD..(r + PAD) * pc + PAD + g.cols];
            distance[r * g.cols..(r + 1) * g.cols].copy_from_slice(src);
        }
        distance.truncate(n);
    }

    /// The march proper on the padded grid (`pc` columns): freezes cells bucket by bucket, up to
    /// `max_distance`, or until the stop cell is frozen and then `margin` metres farther.
    fn march(
        &mut self,
        h: f32,
        pc: usize,
        mut max_distance: f32,
        stop_cell: Option<(usize, f32)>,
        distance: &mut [f32],
    ) {
        self.buckets.resize_with(RING, Vec::new);
        for b in &mut self.buckets {
            b.clear();
        }
        let scale = BUCKETS_PER_CELL / h;
        let bucket_of = |d: f32| (d * scale) as u32 as u64;
        let Some(&first) = self.order.first() else {
            return;
        };
        let (mut b, mut next_seed, mut open) = (bucket_of(distance[first as usize]), 0, 0usize);
        'march: loop {
            // Seeds enter the ring as the front reaches them.
            while let Some(&s) = self.order.get(next_seed) {
                let sb = bucket_of(distance[s as usize]);
                if sb >= b + RING as u64 - 1 {
                    break;
                }
                self.buckets[(sb.max(b) % RING as u64) as usize].push(s);
                open += 1;
                next_seed += 1;
            }
            let slot = (b % RING as u64) as usize;
            while let Some(i) = self.buckets[slot].pop() {
                open -= 1;
                let i = i as usize;
                if self.state[i] & FROZEN != 0 {
                    continue;
                }
                let d = distance[i];
                if d > max_distance {
                    break 'march;
                }
                self.known[i] = d;
                self.state[i] |= FROZEN;
                match stop_cell {
                    Some((k, margin)) if k == i && margin > 0.0 => max_distance = d + margin,
                    Some((k, _)) if k == i => break 'march,
                    _ => {}
                }
                for j in [i - pc, i + pc, i - 1, i + 1] {
                    if self.state[j] != 0 {
                        continue;
                    }
                    let u = eikonal_update(&self.known, j, pc, h);
                    if u < distance[j] {
                        distance[j] = u;
                        let ub = bucket_of(u).clamp(b, b + RING as u64 - 1);
                        self.buckets[(ub % RING as u64) as usize].push(j as u32);
                        open += 1;
                    }
                }
            }
            if open == 0 && next_seed == self.order.len() {
                break;
            }
            b += 1;
        }
    }
}

/// The upwind term of one axis at cell `j` (neighbours `step` apart, on the padded grid):
/// `(u1, alpha, v, h / sqrt(alpha))` for `alpha (u - v)^2 / h^2`, from the smaller frozen
/// neighbour `u1`; second order (`alpha = 9/4`, `v = (4 u1 - u2) / 3`) when the cell beyond it is
/// frozen and no larger (Sethian's scheme). `u1` is `INFINITY` when neither side is frozen.
/// `h / sqrt(alpha)` is `h` or `h / 1.5`, exactly (sqrt(9/4) = 1.5 in floating point).
#[inline(always)]
fn axis_term(known: &[f32], j: usize, step: usize, h: [f32; 2]) -> (f32, f32, f32, f32) {
    debug_assert!(j >= 2 * step && j + 2 * step < known.len());
    // SAFETY: `j` is an open (never blocked) cell of the padded grid, so it lies at least `PAD`
    // = 2 rows and columns inside the border: `j +- 2 * step` is in bounds for `step` 1 or `pc`.
    let at = |k: usize| unsafe { *known.get_unchecked(k) };
    let (l, r) = (at(j - step), at(j + step));
    let (u1, u2) = if l <= r {
        (l, at(j - 2 * step))
    } else {
        (r, at(j + 2 * step))
    };
    if u2 <= u1 {
        (u1, 2.25, (4.0 * u1 - u2) * (1.0 / 3.0), h[1])
    } else {
        (u1, 1.0, u1, h[0])
    }
}

/// Upwind solution of |grad u| = 1 at cell `j` of the padded grid (`pc` columns, cell `h` m)
/// from its frozen neighbours (second order where the stencil allows, first order otherwise).
#[inline(always)]
fn eikonal_update(known: &[f32], j: usize, pc: usize, h: f32) -> f32 {
    let steps = [h, h / 1.5];
    let x = axis_term(known, j, 1, steps);
    let y = axis_term(known, j, pc, steps);
    let one_axis = |(_, _, v, s): (f32, f32, f32, f32)| v + s;
    match (x.0.is_finite(), y.0.is_finite()) {
        (true, true) => {
            let a = x.1 + y.1;
            let b = -2.0 * (x.1 * x.2 + y.1 * y.2);
            let c = x.1 * x.2 * x.2 + y.1 * y.2 * y.2 - h * h;
            let disc = b * b - 4.0 * a * c;
            let u = if disc >= 0.0 {
                (-b + disc.sqrt()) * 0.5 / a
            } else {
                f32::NEG_INFINITY
            };
            // Upwind: the solution must not be below either neighbour it was built from.
            if u >= x.0 && u >= y.0 {
                u
            } else {
                one_axis(x).min(one_axis(y))
            }
        }
        (true, false) => one_axis(x),
        (false, true) => one_axis(y),
        (false, false) => f32::INFINITY,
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
            1.05,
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

    #[test]
    fn marching_beyond_the_stop_cell_finalises_its_whole_distance_ring() {
        // A 21 x 21 open grid seeded along its first row: row 10 is all at 1.0 m. Stopping at
        // one of its cells leaves some of its equals open; a margin of 0.3 m finalises all of
        // them and the rows nearer than 1.3 m, not those beyond.
        let g = GridGeometry {
            origin: Vec2::ZERO,
            cell: 0.1,
            rows: 21,
            cols: 21,
        };
        let passable = vec![true; 21 * 21];
        let seeds: Vec<Seed> = (0..21)
            .map(|c| Seed {
                cell: c,
                distance: 0.0,
            })
            .collect();
        let (mut fm, mut d) = (FastMarching::new(), Vec::new());
        let stop = 10 * 21 + 10;
        fm.solve_until(&g, &passable, &seeds, stop, &mut d);
        assert!((0..21).any(|c| d[10 * 21 + c].is_infinite()));
        fm.solve_until_beyond(&g, &passable, &seeds, stop, 0.3, &mut d);
        for c in 0..21 {
            assert!((d[10 * 21 + c] - 1.0).abs() < 1e-4 && (d[12 * 21 + c] - 1.2).abs() < 1e-4);
            assert!(d[15 * 21 + c].is_infinite());
        }
    }
}

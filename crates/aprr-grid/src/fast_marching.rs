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
///
/// A solve that stops early (at a cell, or at a distance) keeps the march where it stopped, so
/// [`FastMarching::resume_until_beyond`] can answer for another stop cell on the same inputs by
/// cutting that march back or carrying it on: the order in which cells freeze depends on the
/// grid, the passable cells and the seeds alone, never on where the march stops.
#[derive(Debug, Default)]
pub struct FastMarching {
    /// Ring of buckets of open cells.
    buckets: Vec<Vec<u32>>,
    /// Seed indices sorted by distance.
    order: Vec<u32>,
    /// Final distances on the padded grid, `INFINITY` until a cell is frozen.
    known: Vec<f32>,
    /// Tentative distances on the padded grid.
    tentative: Vec<f32>,
    /// Per padded cell: [`FROZEN`], [`SEEDED`], [`BLOCKED`] bits.
    state: Vec<u8>,
    /// The padded cells in the order they froze.
    frozen: Vec<u32>,
    /// Where the march stands.
    at: MarchPoint,
    /// The last solve's grid: rows, columns and the cell size's bits.
    grid: Option<(usize, usize, u32)>,
}

/// Where a march stopped, so that it can go on exactly as if it had never stopped.
#[derive(Clone, Copy, Debug, Default)]
struct MarchPoint {
    /// The current bucket.
    bucket: u64,
    /// Seeds already in the ring.
    next_seed: usize,
    /// Entries in the ring.
    open: usize,
    /// A cell frozen whose neighbours were not updated yet (a march that stopped at its cell).
    pending: Option<usize>,
    /// Nothing is left open.
    done: bool,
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

    /// What [`solve_until_beyond`](Self::solve_until_beyond) with `cell` and `margin` would
    /// write, for the grid, passable cells and seeds of the last solve (the caller's promise:
    /// they are not compared here), from that solve's march: cut back when `cell` froze in it,
    /// carried on otherwise. The same values, bit for bit, as a fresh solve. Without an earlier
    /// solve on a grid of `g`'s shape, `false` and nothing written.
    pub fn resume_until_beyond(
        &mut self,
        g: &GridGeometry,
        cell: usize,
        margin: f32,
        distance: &mut Vec<f32>,
    ) -> bool {
        if self.grid != Some((g.rows, g.cols, g.cell.to_bits())) || cell >= g.len() {
            return false;
        }
        let k = padded_index(cell, g.cols);
        let end = if self.state[k] & FROZEN == 0 {
            self.march(g.cell, g.cols + 2 * PAD, f32::INFINITY, Some((k, margin)));
            self.frozen.len()
        } else {
            let at = self.frozen.iter().position(|&c| c as usize == k);
            let after = at.expect("a frozen cell is in the freeze order") + 1;
            if margin > 0.0 {
                let limit = self.known[k] + margin;
                let known = &self.known;
                match self.frozen[after..]
                    .iter()
                    .position(|&c| known[c as usize] > limit)
                {
                    Some(j) => after + j,
                    None => {
                        self.march(g.cell, g.cols + 2 * PAD, limit, None);
                        self.frozen.len()
                    }
                }
            } else {
                after
            }
        };
        self.write(g, end, distance);
        true
    }

    /// Cells of the padded copy of a `rows x cols` grid (the size of the solver's own buffers).
    pub fn padded_len(rows: usize, cols: usize) -> usize {
        (rows + 2 * PAD) * (cols + 2 * PAD)
    }

    /// Reserves buffers for grids of up to `rows x cols` cells, so later solves allocate nothing
    /// (`distance` passed to a solve needs `rows x cols`).
    pub fn reserve(&mut self, rows: usize, cols: usize) {
        let cells = rows * cols;
        let padded = Self::padded_len(rows, cols);
        for v in [&mut self.known, &mut self.tentative] {
            v.reserve(padded.saturating_sub(v.len()));
        }
        self.state.reserve(padded.saturating_sub(self.state.len()));
        self.order.reserve(cells.saturating_sub(self.order.len()));
        self.frozen.reserve(cells.saturating_sub(self.frozen.len()));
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
        let pad = |k: usize| padded_index(k, g.cols);
        let pn = (g.rows + 2 * PAD) * pc;
        self.grid = Some((g.rows, g.cols, g.cell.to_bits()));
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
        let tentative = &mut self.tentative;
        tentative.clear();
        tentative.resize(pn, f32::INFINITY);
        for s in seeds {
            if s.cell < n && passable[s.cell] && s.distance < tentative[pad(s.cell)] {
                tentative[pad(s.cell)] = s.distance;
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
            tentative[a as usize]
                .total_cmp(&tentative[b as usize])
                .then(a.cmp(&b))
        });
        self.order.dedup();
        self.buckets.resize_with(RING, Vec::new);
        for b in &mut self.buckets {
            b.clear();
        }
        self.frozen.clear();
        let scale = BUCKETS_PER_CELL / g.cell;
        self.at = match self.order.first() {
            Some(&first) => MarchPoint {
                bucket: (tentative[first as usize] * scale) as u32 as u64,
                ..MarchPoint::default()
            },
            None => MarchPoint {
                done: true,
                ..MarchPoint::default()
            },
        };
        self.march(
            g.cell,
            pc,
            max_distance,
            stop_cell.map(|(k, m)| (pad(k), m)),
        );
        let end = self.frozen.len();
        self.write(g, end, distance);
    }

    /// `distance` = the values of the first `end` cells of the freeze order, `INFINITY`
    /// elsewhere (only frozen values are final: cells left open are reported unreached).
    fn write(&self, g: &GridGeometry, end: usize, distance: &mut Vec<f32>) {
        let pc = g.cols + 2 * PAD;
        distance.clear();
        distance.resize(g.len(), f32::INFINITY);
        for r in 0..g.rows {
            let src = &self.known[(r + PAD) * pc + PAD..(r + PAD) * pc + PAD + g.cols];
            distance[r * g.cols..(r + 1) * g.cols].copy_from_slice(src);
        }
        for &c in &self.frozen[end..] {
            let c = c as usize;
            distance[(c / pc - PAD) * g.cols + c % pc - PAD] = f32::INFINITY;
        }
    }

    /// The march proper on the padded grid (`pc` columns, cells `h` m), from where it stands:
    /// freezes cells bucket by bucket, up to `max_distance`, or until the stop cell is frozen
    /// and then `margin` metres farther. It stops where it can go on from.
    fn march(&mut self, h: f32, pc: usize, mut max_distance: f32, stop_cell: Option<(usize, f32)>) {
        let MarchPoint {
            bucket: mut b,
            mut next_seed,
            mut open,
            pending,
            done,
        } = self.at;
        if done {
            return;
        }
        if let Some(i) = pending {
            self.relax(i, h, pc, b, &mut open);
        }
        let bucket_of = |d: f32| (d * (BUCKETS_PER_CELL / h)) as u32 as u64;
        let pending = 'march: loop {
            // Seeds enter the ring as the front reaches them.
            while let Some(&s) = self.order.get(next_seed) {
                let sb = bucket_of(self.tentative[s as usize]);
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
                let d = self.tentative[i];
                if d > max_distance {
                    // Back where it was: the next pop finds it again.
                    self.buckets[slot].push(i as u32);
                    open += 1;
                    break 'march None;
                }
                self.known[i] = d;
                self.state[i] |= FROZEN;
                self.frozen.push(i as u32);
                match stop_cell {
                    Some((k, margin)) if k == i && margin > 0.0 => max_distance = d + margin,
                    Some((k, _)) if k == i => break 'march Some(i),
                    _ => {}
                }
                self.relax(i, h, pc, b, &mut open);
            }
            if open == 0 && next_seed == self.order.len() {
                self.at.done = true;
                return;
            }
            b += 1;
        };
        self.at = MarchPoint {
            bucket: b,
            next_seed,
            open,
            pending,
            done: false,
        };
    }

    /// Updates the open neighbours of the newly frozen cell `i` (bucket `b` is the current one).
    #[inline(always)]
    fn relax(&mut self, i: usize, h: f32, pc: usize, b: u64, open: &mut usize) {
        let scale = BUCKETS_PER_CELL / h;
        for j in [i - pc, i + pc, i - 1, i + 1] {
            if self.state[j] != 0 {
                continue;
            }
            let u = eikonal_update(&self.known, j, pc, h);
            if u < self.tentative[j] {
                self.tentative[j] = u;
                let ub = ((u * scale) as u32 as u64).clamp(b, b + RING as u64 - 1);
                self.buckets[(ub % RING as u64) as usize].push(j as u32);
                *open += 1;
            }
        }
    }
}

/// The padded index of cell `k` of a grid with `cols` columns.
fn padded_index(k: usize, cols: usize) -> usize {
    let pc = cols + 2 * PAD;
    (k / cols + PAD) * pc + k % cols + PAD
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
    /// A 40 x 50 grid with a pseudo-random fifth of its cells blocked and three seeds.
    fn cluttered() -> (GridGeometry, Vec<bool>, Vec<Seed>) {
        let g = GridGeometry {
            origin: Vec2::ZERO,
            cell: 0.05,
            rows: 40,
            cols: 50,
        };
        let mut x = 0x9e37_79b9_u32;
        let passable = (0..g.len())
            .map(|_| {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                x % 5 != 0
            })
            .collect();
        let seeds = [3 * 50 + 4, 3 * 50 + 5, 30 * 50 + 40]
            .map(|cell| Seed {
                cell,
                distance: 0.0,
            })
            .to_vec();
        (g, passable, seeds)
    }

    #[test]
    fn a_resumed_march_gives_a_fresh_solves_values_for_any_stop_cell() {
        let (g, passable, seeds) = cluttered();
        // Near, far, back near, blocked or unreached, and the far corner: the march is cut back
        // and carried on in turn.
        let stops = [
            5 * 50 + 9,
            35 * 50 + 2,
            4 * 50 + 4,
            0,
            20 * 50 + 25,
            g.len() - 1,
            6 * 50 + 6,
        ];
        for margin in [0.0, 0.3] {
            let mut resumed = FastMarching::new();
            let (mut a, mut b) = (Vec::new(), Vec::new());
            assert!(!resumed.resume_until_beyond(&g, stops[0], margin, &mut a));
            resumed.solve_until_beyond(&g, &passable, &seeds, stops[0], margin, &mut a);
            for &stop in &stops[1..] {
                assert!(resumed.resume_until_beyond(&g, stop, margin, &mut a));
                FastMarching::new().solve_until_beyond(&g, &passable, &seeds, stop, margin, &mut b);
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&a), bits(&b), "stop {stop}, margin {margin}");
            }
        }
    }
}

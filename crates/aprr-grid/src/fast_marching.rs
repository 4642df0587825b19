//! Fast marching (second-order upwind eikonal solver, Sethian 1996) on a regular grid: the
//! distance (m) from seed cells through passable cells, with reusable working buffers so that
//! repeated solves allocate nothing once warmed up. A march stopped at a cell keeps its open
//! state, so it can go on to a larger margin beyond that cell ([`FastMarching::resume_beyond`])
//! with the result of a fresh march to that margin, bit for bit.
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
    /// Tentative distances on the padded grid (kept after a solve, so a march can go on).
    tentative: Vec<f32>,
    /// Per padded cell: [`FROZEN`], [`SEEDED`], [`BLOCKED`] bits.
    state: Vec<u8>,
    /// Where the last solve with a stop cell left off, if it can go on.
    paused: Option<Paused>,
}

/// The march's position: the current bucket, the next seed to enter, the open entries.
#[derive(Clone, Copy, Debug)]
struct Cursor {
    bucket: u64,
    next_seed: usize,
    open: usize,
}

/// How a march ended.
#[derive(Clone, Copy, Debug, PartialEq)]
enum End {
    /// No open cell was left.
    Done,
    /// The stop cell was frozen, its neighbours not yet updated (a stop without margin).
    AtStop,
    /// This cell came out of its bucket beyond the limit and was left open (not in a bucket).
    Beyond(u32),
}

/// A solve with a stop cell, as it ended: enough to march on to a larger margin.
#[derive(Clone, Copy, Debug)]
struct Paused {
    /// The grid's rows, columns and cell size (bits).
    dims: (usize, usize, u32),
    /// The stop cell (padded index) and its distance (m).
    stop: usize,
    stop_distance: f32,
    /// The margin (m) the march went to beyond the stop cell.
    margin: f32,
    cursor: Cursor,
    end: End,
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

    /// As [`FastMarching::solve_until_beyond`] on the inputs of the last solve, which stopped at
    /// `cell` (with [`solve_until`](Self::solve_until) or a margin no larger than `margin`):
    /// marches on from where that solve left off instead of from the seeds, with the result of
    /// `solve_until_beyond` bit for bit. Returns false, leaving `distance` as it was, when the
    /// last solve cannot go on so (another grid or stop cell, a margin below its own, no stop
    /// cell). Only the caller knows whether `passable` and the seeds are the last solve's: call
    /// it only then.
    pub fn resume_beyond(
        &mut self,
        g: &GridGeometry,
        cell: usize,
        margin: f32,
        distance: &mut Vec<f32>,
    ) -> bool {
        let margin = non_negative(margin);
        let pc = g.cols + 2 * PAD;
        let Some(p) = self.paused else {
            return false;
        };
        let stop = (cell / g.cols + PAD) * pc + cell % g.cols + PAD;
        if p.dims != (g.rows, g.cols, g.cell.to_bits()) || p.stop != stop || margin < p.margin {
            return false;
        }
        if margin > p.margin && p.end != End::Done {
            let mut cursor = p.cursor;
            let mut tentative = std::mem::take(&mut self.tentative);
            match p.end {
                End::AtStop => self.relax(p.stop, g.cell, pc, &mut cursor, &mut tentative),
                End::Beyond(i) => {
                    self.buckets[(cursor.bucket % RING as u64) as usize].push(i);
                    cursor.open += 1;
                }
                End::Done => {}
            }
            let max_distance = p.stop_distance + margin;
            let end = self.march(g.cell, pc, max_distance, None, &mut cursor, &mut tentative);
            self.tentative = tentative;
            self.paused = Some(Paused {
                margin,
                cursor,
                end,
                ..p
            });
        }
        self.write_known(g, distance);
        true
    }

    /// Cells of the padded copy of a `rows x cols` grid (the size of the solver's own buffers).
    pub fn padded_len(rows: usize, cols: usize) -> usize {
        (rows + 2 * PAD) * (cols + 2 * PAD)
    }

    /// Reserves buffers for grids of up to `rows x cols` cells, so later solves allocate nothing
    /// (the `distance` buffer passed to a solve needs `rows x cols`).
    pub fn reserve(&mut self, rows: usize, cols: usize) {
        let cells = rows * cols;
        let padded = Self::padded_len(rows, cols);
        for v in [&mut self.known, &mut self.tentative] {
            v.reserve(padded.saturating_sub(v.len()));
        }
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
        let mut tentative = std::mem::take(&mut self.tentative);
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
        let stop = stop_cell.map(|(k, m)| (pad(k), m));
        let mut cursor = Cursor {
            bucket: 0,
            next_seed: 0,
            open: 0,
        };
        let end = match self.order.first() {
            None => End::Done,
            Some(&first) => {
                cursor.bucket = bucket_of(tentative[first as usize], g.cell);
                self.march(g.cell, pc, max_distance, stop, &mut cursor, &mut tentative)
            }
        };
        self.tentative = tentative;
        self.paused = stop.map(|(k, margin)| Paused {
            dims: (g.rows, g.cols, g.cell.to_bits()),
            stop: k,
            stop_distance: self.known[k],
            margin: non_negative(margin),
            cursor,
            end,
        });
        // Only frozen values are final: cells left open (early stop) are reported unreached.
        self.write_known(g, distance);
    }

    /// The frozen values of the padded grid's inner `g.rows x g.cols` cells into `distance`.
    fn write_known(&self, g: &GridGeometry, distance: &mut Vec<f32>) {
        let pc = g.cols + 2 * PAD;
        distance.clear();
        for r in 0..g.rows {
            distance.extend_from_slice(&self.known[(r + PAD) * pc + PAD..][..g.cols]);
        }
    }

    /// The march proper on the padded grid (`pc` columns, cells `h` m) from `cursor`: freezes
    /// cells bucket by bucket, up to `max_distance`, or until the stop cell is frozen and then
    /// `margin` metres farther (at once when the margin is not positive).
    fn march(
        &mut self,
        h: f32,
        pc: usize,
        mut max_distance: f32,
        stop_cell: Option<(usize, f32)>,
        cursor: &mut Cursor,
        tentative: &mut [f32],
    ) -> End {
        let ring = RING as u64;
        loop {
            // Seeds enter the ring as the front reaches them.
            while let Some(&s) = self.order.get(cursor.next_seed) {
                let sb = bucket_of(tentative[s as usize], h);
                if sb >= cursor.bucket + ring - 1 {
                    break;
                }
                self.buckets[(sb.max(cursor.bucket) % ring) as usize].push(s);
                cursor.open += 1;
                cursor.next_seed += 1;
            }
            let slot = (cursor.bucket % ring) as usize;
            while let Some(i) = self.buckets[slot].pop() {
                cursor.open -= 1;
                let iu = i as usize;
                if self.state[iu] & FROZEN != 0 {
                    continue;
                }
                let d = tentative[iu];
                if d > max_distance {
                    return End::Beyond(i);
                }
                self.known[iu] = d;
                self.state[iu] |= FROZEN;
                match stop_cell {
                    Some((k, margin)) if k == iu && margin > 0.0 => max_distance = d + margin,
                    Some((k, _)) if k == iu => return End::AtStop,
                    _ => {}
                }
                self.relax(iu, h, pc, cursor, tentative);
            }
            if cursor.open == 0 && cursor.next_seed == self.order.len() {
                return End::Done;
            }
            cursor.bucket += 1;
        }
    }

    /// Updates the open neighbours of the newly frozen cell `i` and files those that came nearer
    /// in their buckets.
    #[inline(always)]
    fn relax(&mut self, i: usize, h: f32, pc: usize, cursor: &mut Cursor, tentative: &mut [f32]) {
        for j in [i - pc, i + pc, i - 1, i + 1] {
            if self.state[j] != 0 {
                continue;
            }
            let u = eikonal_update(&self.known, j, pc, h);
            if u < tentative[j] {
                tentative[j] = u;
                let b = cursor.bucket;
                let ub = bucket_of(u, h).clamp(b, b + RING as u64 - 1);
                self.buckets[(ub % RING as u64) as usize].push(j as u32);
                cursor.open += 1;
            }
        }
    }
}

/// The bucket of distance `d` on a grid of `h` m cells (`d` rounded down to a quarter cell).
#[inline(always)]
fn bucket_of(d: f32, h: f32) -> u64 {
    (d * (BUCKETS_PER_CELL / h)) as u32 as u64
}

/// A margin as the march reads it: a margin that is not positive (or NaN) stops at the cell.
fn non_negative(margin: f32) -> f32 {
    if margin > 0.0 { margin } else { 0.0 }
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

    /// A 60 x 70 grid of 5 cm cells with a wall and scattered blocks, seeded at two corners.
    fn cluttered() -> (GridGeometry, Vec<bool>, Vec<Seed>) {
        let g = GridGeometry {
            origin: Vec2::ZERO,
            cell: 0.05,
            rows: 60,
            cols: 70,
        };
        let mut passable = vec![true; g.len()];
        for r in 0..50 {
            passable[r * 70 + 30] = false;
        }
        for k in (0..g.len()).step_by(37) {
            passable[k] = false;
        }
        let seeds = vec![
            Seed {
                cell: 61 * 70 - 1 - 70,
                distance: 0.0,
            },
            Seed {
                cell: 70 + 1,
                distance: 0.4,
            },
        ];
        (g, passable, seeds)
    }

    #[test]
    fn a_march_resumed_beyond_its_stop_equals_a_fresh_one_bit_for_bit() {
        let (g, passable, seeds) = cluttered();
        let (mut fm, mut fresh, mut resumed) = (FastMarching::new(), Vec::new(), Vec::new());
        for stop in (0..g.len()).step_by(97).filter(|&k| passable[k]) {
            for (first, then) in [(0.0, 1.0), (0.3, 1.0), (0.05, 0.4), (1.0, 1.0), (0.0, 0.0)] {
                fm.solve_until_beyond(&g, &passable, &seeds, stop, then, &mut fresh);
                fm.solve_until_beyond(&g, &passable, &seeds, stop, first, &mut resumed);
                assert!(fm.resume_beyond(&g, stop, then, &mut resumed));
                let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(
                    bits(&fresh),
                    bits(&resumed),
                    "stop {stop}, {first} -> {then}"
                );
            }
        }
    }

    #[test]
    fn a_march_goes_on_only_from_its_own_stop_to_a_margin_no_smaller() {
        let (g, passable, seeds) = cluttered();
        let (mut fm, mut d) = (FastMarching::new(), Vec::new());
        assert!(!fm.resume_beyond(&g, 0, 1.0, &mut d));
        fm.solve_until_beyond(&g, &passable, &seeds, 700, 0.5, &mut d);
        let before = d.clone();
        assert!(!fm.resume_beyond(&g, 701, 1.0, &mut d));
        assert!(!fm.resume_beyond(&g, 700, 0.2, &mut d));
        let other = GridGeometry { rows: 59, ..g };
        assert!(!fm.resume_beyond(&other, 700, 1.0, &mut d));
        assert_eq!(d, before);
        fm.solve(&g, &passable, &seeds, f32::INFINITY, &mut d);
        assert!(!fm.resume_beyond(&g, 700, 1.0, &mut d));
    }

    #[test]
    fn a_march_that_never_reached_its_stop_resumes_to_the_same_field() {
        // The stop cell is walled in: the march covers the seeds' whole region without it.
        let (g, mut passable, seeds) = cluttered();
        let stop = 20 * 70 + 60;
        for k in [stop - 1, stop + 1, stop - 70, stop + 70] {
            passable[k] = false;
        }
        let (mut fm, mut fresh, mut resumed) = (FastMarching::new(), Vec::new(), Vec::new());
        fm.solve_until_beyond(&g, &passable, &seeds, stop, 1.0, &mut fresh);
        fm.solve_until(&g, &passable, &seeds, stop, &mut resumed);
        assert!(fm.resume_beyond(&g, stop, 1.0, &mut resumed));
        assert!(resumed[stop].is_infinite());
        assert_eq!(fresh, resumed);
    }
}

//! Dilation of a blocked-cell mask by a disk of `d` cells (the planner's obstacle inflation).
//!
//! A disk is a union of horizontal runs: row offset `dy` covers columns within
//! `floor(sqrt(d^2 - dy^2))`. Each distinct half-width is a horizontal dilation computed once per
//! row (shifted ORs of byte rows, which vectorise), and a cell is free when none of the `2d + 1`
//! rows of its disk has a blocked cell in its run. The cost is a few byte operations per cell
//! instead of one prefix-sum lookup per row of the disk.

/// Reusable buffers for [`DiskDilation::free_cells`].
#[derive(Clone, Debug, Default)]
pub struct DiskDilation {
    /// Horizontal dilations: for each distinct half-width, `rows + 2d` rows of `cols` bytes.
    runs: Vec<u8>,
    /// One output row being accumulated.
    acc: Vec<u8>,
    /// Per row offset `|dy|` of the disk: its half-width.
    halves: Vec<usize>,
    /// The distinct half-widths (one plane of `runs` each), widest first.
    widths: Vec<usize>,
    /// Per row offset `|dy|`: the plane of `runs` holding its half-width.
    plane_of: Vec<usize>,
}

impl DiskDilation {
    /// A dilation with empty buffers.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reserves buffers for grids of up to `rows x cols` cells and disks up to `d` cells, so
    /// later calls allocate nothing.
    pub fn reserve(&mut self, rows: usize, cols: usize, d: usize) {
        let need = (d + 1) * (rows + 2 * d) * cols;
        self.runs.reserve(need.saturating_sub(self.runs.len()));
        self.acc.reserve(cols.saturating_sub(self.acc.len()));
        for v in [&mut self.halves, &mut self.widths, &mut self.plane_of] {
            v.reserve((d + 1).saturating_sub(v.len()));
        }
    }

    /// Writes into `free` (`rows x cols`) whether no blocked cell lies within the disk of `d`
    /// cells around each cell. `blocked` (non-zero = blocked) is the grid padded by `d` cells on
    /// every side: `(rows + 2d) x (cols + 2d)`, row-major.
    pub fn free_cells(
        &mut self,
        blocked: &[u8],
        rows: usize,
        cols: usize,
        d: usize,
        free: &mut Vec<bool>,
    ) {
        let (prow, pcols) = (rows + 2 * d, cols + 2 * d);
        debug_assert_eq!(blocked.len(), prow * pcols);
        self.disk_rows(d);
        let widths = &self.widths;
        // runs[w_index][pr][c] = OR of blocked[pr][d + c - w ..= d + c + w].
        self.runs.clear();
        self.runs.resize(widths.len() * prow * cols, 0);
        for (wi, &w) in widths.iter().enumerate() {
            let plane = &mut self.runs[wi * prow * cols..(wi + 1) * prow * cols];
            for (pr, out) in plane.chunks_exact_mut(cols).enumerate() {
                let row = &blocked[pr * pcols..(pr + 1) * pcols];
                for k in d - w..=d + w {
                    for (o, &b) in out.iter_mut().zip(&row[k..k + cols]) {
                        *o |= b;
                    }
                }
            }
        }
        free.clear();
        free.resize(rows * cols, false);
        self.acc.clear();
        self.acc.resize(cols, 0);
        for r in 0..rows {
            self.acc.fill(0);
            for pr in r..=r + 2 * d {
                let wi = self.plane_of[pr.abs_diff(r + d)];
                let run = &self.runs[(wi * prow + pr) * cols..(wi * prow + pr + 1) * cols];
                for (a, &b) in self.acc.iter_mut().zip(run) {
                    *a |= b;
                }
            }
            for (f, &a) in free[r * cols..(r + 1) * cols].iter_mut().zip(&self.acc) {
                *f = a == 0;
            }
        }
    }

    /// Fills `halves`, `widths` and `plane_of` for a disk of `d` cells.
    fn disk_rows(&mut self, d: usize) {
        self.halves.clear();
        self.halves.extend((0..=d).map(|dy| half_width(d, dy)));
        self.widths.clear();
        self.plane_of.clear();
        for &h in &self.halves {
            // Half-widths fall as |dy| grows, so equal ones are adjacent.
            if self.widths.last() != Some(&h) {
                self.widths.push(h);
            }
            self.plane_of.push(self.widths.len() - 1);
        }
    }
}

/// Half-width of the disk of radius `d` at row offset `dy`: `floor(sqrt(d^2 - dy^2))`.
fn half_width(d: usize, dy: usize) -> usize {
    ((d * d - dy * dy) as f64).sqrt() as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The disk test cell by cell.
    fn brute(blocked: &[u8], rows: usize, cols: usize, d: usize) -> Vec<bool> {
        let pcols = cols + 2 * d;
        let mut free = vec![true; rows * cols];
        for r in 0..rows {
            for c in 0..cols {
                for dy in -(d as i64)..=d as i64 {
                    let h = half_width(d, dy.unsigned_abs() as usize) as i64;
                    for dx in -h..=h {
                        let (pr, pc) = (
                            (r as i64 + d as i64 + dy) as usize,
                            (c as i64 + d as i64 + dx) as usize,
                        );
                        if blocked[pr * pcols + pc] != 0 {
                            free[r * cols + c] = false;
                        }
                    }
                }
            }
        }
        free
    }

    #[test]
    fn matches_the_cell_by_cell_disk_for_every_radius() {
        let (rows, cols) = (23, 31);
        let mut state = 12345u64;
        let mut dil = DiskDilation::new();
        let mut free = Vec::new();
        for d in 0..=4 {
            let (prow, pcols) = (rows + 2 * d, cols + 2 * d);
            let blocked: Vec<u8> = (0..prow * pcols)
                .map(|_| {
                    state = state
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    (state >> 33).is_multiple_of(29) as u8
                })
                .collect();
            dil.free_cells(&blocked, rows, cols, d, &mut free);
            assert_eq!(free, brute(&blocked, rows, cols, d), "d = {d}");
        }
    }

    #[test]
    fn one_blocked_cell_blocks_exactly_its_disk() {
        let (rows, cols, d) = (9, 9, 3);
        let pcols = cols + 2 * d;
        let mut blocked = vec![0u8; (rows + 2 * d) * pcols];
        blocked[(4 + d) * pcols + 4 + d] = 1;
        let mut free = Vec::new();
        DiskDilation::new().free_cells(&blocked, rows, cols, d, &mut free);
        // 29 cells within radius 3 on the integer lattice under the floor-of-sqrt rule.
        assert_eq!(free.iter().filter(|&&f| !f).count(), 29);
        assert!(!free[4 * cols + 1] && free[cols + 1]);
    }
}

//! [`DilationCache`]: a [`DiskDilation`] that remembers its last results, one per dilation
//! radius, and returns a remembered one when the same padded mask comes again. The planner's
//! masks repeat often: the three map-field planners of a policy dilate the same window at every
//! step, and a turn that saw no new obstacle gives the same mask as the step before. The free
//! cells are a pure function of the mask, its size and the radius, so a hit is exact.

use crate::disk_dilation::DiskDilation;

/// Radii remembered at once (the planner's two: its dilation and the smaller one it replans with).
const ENTRIES: usize = 2;

/// One remembered dilation.
#[derive(Clone, Debug, Default)]
struct Entry {
    /// Rows, columns and radius of the dilation.
    key: (usize, usize, usize),
    /// The padded mask it was computed from.
    blocked: Vec<u8>,
    /// Its free cells.
    free: Vec<bool>,
}

/// A disk dilation with its last results (see the module's text).
#[derive(Clone, Debug, Default)]
pub struct DilationCache {
    dilation: DiskDilation,
    /// Remembered dilations, the most recently computed last.
    entries: Vec<Entry>,
    /// Calls answered from memory (for tests and counts).
    hits: u64,
}

impl DilationCache {
    /// An empty cache.
    pub fn new() -> Self {
        Self::default()
    }

    /// Reserves buffers for grids of up to `rows x cols` cells and disks up to `d` cells.
    pub fn reserve(&mut self, rows: usize, cols: usize, d: usize) {
        self.dilation.reserve(rows, cols, d);
    }

    /// [`DiskDilation::free_cells`] of `blocked` (`(rows + 2d) x (cols + 2d)`, row-major),
    /// copied into `free`: from memory when the last dilation of this size and radius had the
    /// same mask, computed (and remembered) otherwise.
    pub fn free_cells(
        &mut self,
        blocked: &[u8],
        rows: usize,
        cols: usize,
        d: usize,
        free: &mut Vec<bool>,
    ) {
        let key = (rows, cols, d);
        if let Some(e) = self
            .entries
            .iter()
            .find(|e| e.key == key && e.blocked == blocked)
        {
            free.clear();
            free.extend_from_slice(&e.free);
            self.hits += 1;
            return;
        }
        self.dilation.free_cells(blocked, rows, cols, d, free);
        // Replace the entry of this radius, else the oldest once full.
        let at = match self.entries.iter().position(|e| e.key.2 == d) {
            Some(i) => i,
            None if self.entries.len() < ENTRIES => {
                self.entries.push(Entry::default());
                self.entries.len() - 1
            }
            None => 0,
        };
        let mut e = self.entries.remove(at);
        e.key = key;
        e.blocked.clear();
        e.blocked.extend_from_slice(blocked);
        e.free.clear();
        e.free.extend_from_slice(free);
        self.entries.push(e);
    }

    /// Calls answered from memory so far.
    pub fn hits(&self) -> u64 {
        self.hits
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A padded mask of `rows x cols` cells and radius `d` with a few blocked cells.
    fn mask(rows: usize, cols: usize, d: usize, blocked: &[(usize, usize)]) -> Vec<u8> {
        let pcols = cols + 2 * d;
        let mut m = vec![0u8; (rows + 2 * d) * pcols];
        for &(r, c) in blocked {
            m[(r + d) * pcols + c + d] = 1;
        }
        m
    }

    fn direct(blocked: &[u8], rows: usize, cols: usize, d: usize) -> Vec<bool> {
        let mut free = Vec::new();
        DiskDilation::new().free_cells(blocked, rows, cols, d, &mut free);
        free
    }

    #[test]
    fn a_repeated_mask_is_answered_from_memory_and_a_changed_one_is_computed() {
        let (rows, cols) = (20, 24);
        let a3 = mask(rows, cols, 3, &[(5, 5), (10, 20)]);
        let b3 = mask(rows, cols, 3, &[(5, 5), (10, 21)]);
        let a1 = mask(rows, cols, 1, &[(5, 5), (10, 20)]);
        let mut cache = DilationCache::new();
        let mut free = Vec::new();
        let call = |cache: &mut DilationCache, m: &[u8], d: usize, free: &mut Vec<bool>| {
            cache.free_cells(m, rows, cols, d, free);
            assert_eq!(*free, direct(m, rows, cols, d));
            cache.hits()
        };
        assert_eq!(call(&mut cache, &a3, 3, &mut free), 0);
        assert_eq!(
            call(&mut cache, &a3, 3, &mut free),
            1,
            "same mask: remembered"
        );
        // Two radii are remembered side by side.
        assert_eq!(call(&mut cache, &a1, 1, &mut free), 1);
        assert_eq!(call(&mut cache, &a3, 3, &mut free), 2);
        assert_eq!(call(&mut cache, &a1, 1, &mut free), 3);
        // One changed cell: computed anew, and it replaces its radius's entry.
        assert_eq!(call(&mut cache, &b3, 3, &mut free), 3);
        assert_eq!(call(&mut cache, &b3, 3, &mut free), 4);
        assert_eq!(call(&mut cache, &a3, 3, &mut free), 4);
        // The same bytes read as another size (24 x 20 instead of 20 x 24) are another dilation.
        let mut other = Vec::new();
        cache.free_cells(&a3, cols, rows, 3, &mut other);
        assert_eq!(other, direct(&a3, cols, rows, 3));
        assert_eq!(cache.hits(), 4);
    }

    #[test]
    fn a_third_radius_evicts_the_oldest() {
        let (rows, cols) = (8, 8);
        let masks: Vec<_> = (1..=3).map(|d| mask(rows, cols, d, &[(4, 4)])).collect();
        let mut cache = DilationCache::new();
        let mut free = Vec::new();
        for (i, m) in masks.iter().enumerate() {
            cache.free_cells(m, rows, cols, i + 1, &mut free);
        }
        assert_eq!(cache.hits(), 0);
        // Radius 1 was the oldest: gone; 2 and 3 are remembered.
        cache.free_cells(&masks[1], rows, cols, 2, &mut free);
        cache.free_cells(&masks[2], rows, cols, 3, &mut free);
        assert_eq!(cache.hits(), 2);
        cache.free_cells(&masks[0], rows, cols, 1, &mut free);
        assert_eq!(cache.hits(), 2);
        assert_eq!(free, direct(&masks[0], rows, cols, 1));
    }
}

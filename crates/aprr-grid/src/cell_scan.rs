//! Scans of a run of cells for those that pass a test, 64 cells at a time: a branch-free pass
//! over the chunk (which the compiler vectorises) says whether any cell passes, and only such
//! chunks are tested cell by cell, so a sparse answer (frontier cells, goal cells) costs little
//! more than reading the run.

/// Cells per chunk.
const CHUNK: usize = 64;

/// Pushes `start + i` onto `out` for every `i` in `0..len` with `test(i)`, in increasing order.
/// `test` should read slices of at least `len` cells without branching (`&` and `|` on
/// comparisons, not `&&` and `||`).
#[inline]
pub fn push_cells_where(
    start: usize,
    len: usize,
    out: &mut Vec<usize>,
    test: impl Fn(usize) -> bool,
) {
    let mut i = 0;
    while i < len {
        let n = (len - i).min(CHUNK);
        let any = (i..i + n).fold(0u8, |a, k| a | u8::from(test(k)));
        if any != 0 {
            out.extend((i..i + n).filter(|&k| test(k)).map(|k| start + k));
        }
        i += n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_passing_cell_is_pushed_once_in_order_across_mask_boundaries() {
        for len in [0, 1, 63, 64, 65, 130, 200] {
            let test = |i: usize| i % 7 == 3 || i == 63 || i == 64 || i + 1 == len;
            let mut out = vec![99];
            out.clear();
            push_cells_where(1000, len, &mut out, test);
            let expected: Vec<usize> = (0..len).filter(|&i| test(i)).map(|i| 1000 + i).collect();
            assert_eq!(out, expected, "len {len}");
        }
    }
}

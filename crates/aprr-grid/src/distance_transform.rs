//! Exact Euclidean distance transform (Felzenszwalb and Huttenlocher, 2012): for every cell, the
//! distance in cells from its centre to the centre of the nearest blocked cell.

/// Squared 1D distance transform of `f` (0 at sources, a large value elsewhere), in place.
fn edt_1d(f: &mut [f64], v: &mut [usize], z: &mut [f64], out: &mut [f64]) {
    let n = f.len();
    let parabola = |q: usize, p: usize, f: &[f64]| {
        ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q as f64 - p as f64))
    };
    let mut k = 0;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let mut s = parabola(q, v[k], f);
        while s <= z[k] {
            k -= 1;
            s = parabola(q, v[k], f);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, o) in out.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let d = q as f64 - v[k] as f64;
        *o = d * d + f[v[k]];
    }
    f.copy_from_slice(out);
}

/// Distance (in cells) from each cell to the nearest `blocked` cell; `rows x cols`, row-major.
/// Cells are infinitely far when nothing is blocked.
pub fn distance_to_blocked(blocked: &[bool], rows: usize, cols: usize) -> Vec<f32> {
    // Larger than any squared distance in the grid, small enough to keep f64 exact.
    let big = 4.0 * ((rows + cols) as f64).powi(2) + 1.0;
    let mut g: Vec<f64> = blocked.iter().map(|&b| if b { 0.0 } else { big }).collect();
    let n = rows.max(cols);
    let (mut f, mut out) = (vec![0.0; n], vec![0.0; n]);
    let (mut v, mut z) = (vec![0usize; n], vec![0.0f64; n + 1]);
    for c in 0..cols {
        for r in 0..rows {
            f[r] = g[r * cols + c];
        }
        edt_1d(&mut f[..rows], &mut v, &mut z, &mut out[..rows]);
        for r in 0..rows {
            g[r * cols + c] = f[r];
        }
    }
    for r in 0..rows {
        let row = &mut g[r * cols..(r + 1) * cols];
        f[..cols].copy_from_slice(row);
        edt_1d(&mut f[..cols], &mut v, &mut z, &mut out[..cols]);
        row.copy_from_slice(&f[..cols]);
    }
    g.into_iter()
        .map(|d| {
            if d >= big * 0.5 {
                f32::INFINITY
            } else {
                d.sqrt() as f32
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let (rows, cols) = (13, 17);
        let blocked: Vec<bool> = (0..rows * cols).map(|i| (i * 7919) % 23 == 0).collect();
        let d = distance_to_blocked(&blocked, rows, cols);
        for (i, &di) in d.iter().enumerate() {
            let (r, c) = ((i / cols) as f32, (i % cols) as f32);
            let brute = (0..rows * cols)
                .filter(|&j| blocked[j])
                .map(|j| (((j / cols) as f32 - r).powi(2) + ((j % cols) as f32 - c).powi(2)).sqrt())
                .fold(f32::INFINITY, f32::min);
            assert!((di - brute).abs() < 1e-4, "cell {i}: {di} vs {brute}");
        }
    }
}

//! Geodesic distance fields by the fast marching method (first-order upwind eikonal solver,
//! Sethian 1996) over the navigable grid, from many continuous source points at once.
//!
//! Cells within two cells of a source start from their exact Euclidean distance, which removes the
//! first-order scheme's error at point sources; queries interpolate bilinearly between cell
//! centres in O(1).

use crate::grid::GridGeometry;
use crate::nav_grid::NavGrid;
use glam::Vec2;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Radius (in cells) around each source initialised with exact distances.
const EXACT_RADIUS: isize = 2;

/// A geodesic distance field: metres from each navigable cell centre to the nearest source,
/// `INFINITY` where no source is reachable.
#[derive(Clone, Debug)]
pub struct GeodesicField {
    /// Grid placement (the nav grid's).
    pub geometry: GridGeometry,
    /// `[rows, cols]` metres.
    pub distance: Vec<f32>,
}

impl GeodesicField {
    /// Fast marching from `sources` (m) over the navigable cells of `nav`. Sources off the
    /// navigable area are ignored.
    pub fn compute(nav: &NavGrid, sources: &[Vec2]) -> Self {
        let g = nav.geometry;
        let mut distance = vec![f32::INFINITY; g.len()];
        let mut heap = BinaryHeap::new();
        for &s in sources {
            seed_source(nav, s, &mut distance);
        }
        for (i, &d) in distance.iter().enumerate() {
            if d.is_finite() {
                heap.push(Reverse((d.to_bits(), i as u32)));
            }
        }
        let mut frozen = vec![false; g.len()];
        while let Some(Reverse((bits, i))) = heap.pop() {
            let i = i as usize;
            if frozen[i] || f32::from_bits(bits) > distance[i] {
                continue;
            }
            frozen[i] = true;
            for j in g.neighbors4(i) {
                if frozen[j] || !nav.navigable[j] {
                    continue;
                }
                let u = eikonal_update(&g, &distance, &frozen, j);
                if u < distance[j] {
                    distance[j] = u;
                    heap.push(Reverse((u.to_bits(), j as u32)));
                }
            }
        }
        Self { geometry: g, distance }
    }

    /// Geodesic distance at `p` (m): bilinear interpolation of the finite cell values around it,
    /// `INFINITY` when none is finite.
    #[inline]
    pub fn distance_at(&self, p: Vec2) -> f32 {
        let g = &self.geometry;
        let q = (p - g.origin) / g.cell - Vec2::splat(0.5);
        let (c0, r0) = (q.x.floor(), q.y.floor());
        let (tx, ty) = (q.x - c0, q.y - r0);
        let (mut sum, mut wsum) = (0.0, 0.0);
        for (dr, dc, w) in [(0, 0, (1.0 - tx) * (1.0 - ty)), (0, 1, tx * (1.0 - ty)), (1, 0, (1.0 - tx) * ty), (1, 1, tx * ty)] {
            let (r, c) = (r0 as isize + dr, c0 as isize + dc);
            if r < 0 || c < 0 || r as usize >= g.rows || c as usize >= g.cols {
                continue;
            }
            let d = self.distance[g.index(r as usize, c as usize)];
            if d.is_finite() && w > 0.0 {
                sum += w * d;
                wsum += w;
            }
        }
        if wsum > 0.0 { sum / wsum } else { f32::INFINITY }
    }

    /// Bytes held by the field.
    pub fn memory_bytes(&self) -> usize {
        self.distance.len() * size_of::<f32>()
    }
}

fn seed_source(nav: &NavGrid, s: Vec2, distance: &mut [f32]) {
    let g = &nav.geometry;
    let Some((r, c)) = g.cell_of(s) else { return };
    if !nav.navigable[g.index(r, c)] {
        return;
    }
    for dr in -EXACT_RADIUS..=EXACT_RADIUS {
        for dc in -EXACT_RADIUS..=EXACT_RADIUS {
            let (rr, cc) = (r as isize + dr, c as isize + dc);
            if rr < 0 || cc < 0 || rr as usize >= g.rows || cc as usize >= g.cols {
                continue;
            }
            let i = g.index(rr as usize, cc as usize);
            // Exact only where the straight line is free: otherwise leave it to the marching.
            let center = g.center(rr as usize, cc as usize);
            if nav.navigable[i] && nav.segment_is_free(s, center) {
                distance[i] = distance[i].min((center - s).length());
            }
        }
    }
}

/// First-order upwind solution of |grad u| = 1 at cell `j` from its frozen neighbours.
fn eikonal_update(g: &GridGeometry, distance: &[f32], frozen: &[bool], j: usize) -> f32 {
    let (r, c) = (j / g.cols, j % g.cols);
    let val = |i: usize| if frozen[i] { distance[i] } else { f32::INFINITY };
    let mut a = f32::INFINITY;
    if c > 0 {
        a = a.min(val(j - 1));
    }
    if c + 1 < g.cols {
        a = a.min(val(j + 1));
    }
    let mut b = f32::INFINITY;
    if r > 0 {
        b = b.min(val(j - g.cols));
    }
    if r + 1 < g.rows {
        b = b.min(val(j + g.cols));
    }
    let h = g.cell;
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    if hi - lo >= h {
        lo + h
    } else {
        let s = lo + hi;
        (s + (2.0 * h * h - (hi - lo).powi(2)).sqrt()) / 2.0
    }
}

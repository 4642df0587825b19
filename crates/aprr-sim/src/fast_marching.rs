//! Geodesic distance fields by the fast marching method (second-order upwind eikonal solver,
//! Sethian 1996) over the navigable grid, from many continuous source points at once.
//!
//! Cells within four cells of a source start from their exact Euclidean distance, which removes the
//! scheme's large error at point sources (with it, under 0.5% of Euclidean in free space); queries interpolate bilinearly between cell
//! centres in O(1).

use crate::grid::GridGeometry;
use crate::nav_grid::NavGrid;
use glam::Vec2;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Radius (in cells) around each source initialised with exact distances.
const EXACT_RADIUS: isize = 4;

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
        // Exactly initialised cells keep their values: the marching must not overwrite them.
        let seeded: Vec<bool> = distance.iter().map(|d| d.is_finite()).collect();
        let mut frozen = vec![false; g.len()];
        while let Some(Reverse((bits, i))) = heap.pop() {
            let i = i as usize;
            if frozen[i] || f32::from_bits(bits) > distance[i] {
                continue;
            }
            frozen[i] = true;
            for j in g.neighbors4(i) {
                if frozen[j] || seeded[j] || !nav.navigable[j] {
                    continue;
                }
                let u = eikonal_update(&g, &distance, &frozen, j);
                if u < distance[j] {
                    distance[j] = u;
                    heap.push(Reverse((u.to_bits(), j as u32)));
                }
            }
        }
        Self {
            geometry: g,
            distance,
        }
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
        for (dr, dc, w) in [
            (0, 0, (1.0 - tx) * (1.0 - ty)),
            (0, 1, tx * (1.0 - ty)),
            (1, 0, (1.0 - tx) * ty),
            (1, 1, tx * ty),
        ] {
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
        if wsum > 0.0 {
            sum / wsum
        } else {
            f32::INFINITY
        }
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

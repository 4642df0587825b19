//! Geodesic distance fields over the navigable grid by fast marching (`aprr_grid`, second order),
//! from many continuous source points at once.
//!
//! Cells within four cells of a source start from their exact Euclidean distance, which removes the
//! scheme's large error at point sources (with it, under 0.5% of Euclidean in free space);
//! queries interpolate bilinearly between cell centres in O(1).

use crate::nav_grid::NavGrid;
use aprr_grid::{FastMarching, GridGeometry, Seed};
use glam::Vec2;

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
        let mut seeds = Vec::new();
        for &s in sources {
            seed_source(nav, s, &mut seeds);
        }
        let mut distance = Vec::new();
        FastMarching::new().solve(
            &nav.geometry,
            &nav.navigable,
            &seeds,
            f32::INFINITY,
            &mut distance,
        );
        Self {
            geometry: nav.geometry,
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

fn seed_source(nav: &NavGrid, s: Vec2, seeds: &mut Vec<Seed>) {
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
            let cell = g.index(rr as usize, cc as usize);
            // Exact only where the straight line is free: otherwise leave it to the marching.
            let center = g.center(rr as usize, cc as usize);
            if nav.navigable[cell] && nav.segment_is_free(s, center) {
                seeds.push(Seed {
                    cell,
                    distance: (center - s).length(),
                });
            }
        }
    }
}

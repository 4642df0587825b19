//! The navigable grid: 5 cm cells of free floor eroded by the agent radius (TASK.md section 3).
//!
//! A cell is blocked when it lies outside the floor area or under a solid that starts below the
//! agent's height; cells are rasterised conservatively (any overlap blocks). A cell is navigable
//! when its clearance, the distance from its centre to the nearest blocked cell's edge, is at
//! least the agent radius.

use crate::scene::Scene;
use crate::shape::{Rect, Shape};
use aprr_grid::{GridGeometry, distance_to_blocked};
use glam::Vec2;

/// Navigability of the floor for an agent of a given radius.
#[derive(Clone, Debug)]
pub struct NavGrid {
    /// Grid placement.
    pub geometry: GridGeometry,
    /// Agent radius the grid was eroded by (m).
    pub radius: f32,
    /// `[rows, cols]`: obstacle or outside the floor.
    pub blocked: Vec<bool>,
    /// `[rows, cols]`: distance to the nearest blocked cell's edge (m).
    pub clearance: Vec<f32>,
    /// `[rows, cols]`: the agent's centre may be in this cell.
    pub navigable: Vec<bool>,
    /// `[rows, cols]`: 4-connected component label of navigable cells (`u32::MAX` elsewhere).
    pub component: Vec<u32>,
}

impl NavGrid {
    /// Builds the grid over `floor` (the union of floor rectangles, m) for `scene`'s solids that
    /// start below `agent_height` (m), eroded by `radius` (m).
    pub fn build(scene: &Scene, floor: &[Rect], cell: f32, radius: f32, agent_height: f32) -> Self {
        let bounds = floor
            .iter()
            .copied()
            .reduce(|a, b| Rect::new(a.min.min(b.min), a.max.max(b.max)))
            .unwrap_or(Rect::new(Vec2::ZERO, Vec2::ZERO))
            .grown(2.0 * cell);
        let size = bounds.size() / cell;
        let geometry = GridGeometry {
            origin: bounds.min,
            cell,
            rows: size.y.ceil() as usize,
            cols: size.x.ceil() as usize,
        };
        let mut blocked = vec![true; geometry.len()];
        for r in floor {
            // Cells whose centre is on the floor are floor.
            for_cells(&geometry, r.grown(-0.5 * cell), |i| blocked[i] = false);
        }
        for s in scene
            .solids
            .iter()
            .filter(|s| s.shape.aabb().min.z < agent_height)
        {
            rasterize(&geometry, &s.shape, &mut blocked);
        }
        let dist = distance_to_blocked(&blocked, geometry.rows, geometry.cols);
        let clearance: Vec<f32> = dist.iter().map(|d| (d - 0.5) * cell).collect();
        let navigable: Vec<bool> = clearance.iter().map(|&c| c >= radius).collect();
        let component = label_components(&geometry, &navigable);
        Self {
            geometry,
            radius,
            blocked,
            clearance,
            navigable,
            component,
        }
    }

    /// Whether the agent's centre may be at `p` (m).
    #[inline]
    pub fn is_navigable(&self, p: Vec2) -> bool {
        self.geometry
            .cell_of(p)
            .is_some_and(|(r, c)| self.navigable[self.geometry.index(r, c)])
    }

    /// Component label at `p`, if navigable.
    pub fn component_at(&self, p: Vec2) -> Option<u32> {
        let (r, c) = self.geometry.cell_of(p)?;
        let i = self.geometry.index(r, c);
        self.navigable[i].then_some(self.component[i])
    }

    /// Whether the straight segment `a -> b` keeps the agent on navigable cells, checked every
    /// half cell (the OVMM motion model rejects a colliding move whole).
    pub fn segment_is_free(&self, a: Vec2, b: Vec2) -> bool {
        let n = ((b - a).length() / (0.5 * self.geometry.cell))
            .ceil()
            .max(1.0) as usize;
        (0..=n).all(|k| self.is_navigable(a + (b - a) * (k as f32 / n as f32)))
    }

    /// Label of the largest navigable component (ties: the lowest label), if any cell is navigable.
    pub fn largest_component(&self) -> Option<u32> {
        let mut sizes = std::collections::BTreeMap::<u32, usize>::new();
        for (i, &n) in self.navigable.iter().enumerate() {
            if n {
                *sizes.entry(self.component[i]).or_default() += 1;
            }
        }
        sizes
            .iter()
            .max_by_key(|(label, n)| (**n, std::cmp::Reverse(**label)))
            .map(|(l, _)| *l)
    }

    /// Bytes held by the grid's buffers.
    pub fn memory_bytes(&self) -> usize {
        self.geometry.len() * (2 * size_of::<bool>() + size_of::<f32>() + size_of::<u32>())
    }
}

/// Calls `f` for every cell whose square overlaps `r`.
fn for_cells(g: &GridGeometry, r: Rect, mut f: impl FnMut(usize)) {
    let lo = ((r.min - g.origin) / g.cell).floor();
    let hi = ((r.max - g.origin) / g.cell).ceil();
    let c0 = lo.x.max(0.0) as usize;
    let r0 = lo.y.max(0.0) as usize;
    let c1 = (hi.x.max(0.0) as usize).min(g.cols);
    let r1 = (hi.y.max(0.0) as usize).min(g.rows);
    for row in r0..r1 {
        for col in c0..c1 {
            f(g.index(row, col));
        }
    }
}

fn rasterize(g: &GridGeometry, shape: &Shape, blocked: &mut [bool]) {
    match shape {
        Shape::Cuboid(_) => for_cells(g, shape.footprint(), |i| blocked[i] = true),
        Shape::Cylinder(c) => for_cells(g, shape.footprint(), |i| {
            let cell_rect = {
                let center = g.center(i / g.cols, i % g.cols);
                Rect::from_center(center, Vec2::splat(g.cell))
            };
            if cell_rect.distance_to(c.center) <= c.radius {
                blocked[i] = true;
            }
        }),
    }
}

fn label_components(g: &GridGeometry, navigable: &[bool]) -> Vec<u32> {
    let mut label = vec![u32::MAX; g.len()];
    let mut next = 0;
    let mut stack = Vec::new();
    for seed in 0..g.len() {
        if !navigable[seed] || label[seed] != u32::MAX {
            continue;
        }
        label[seed] = next;
        stack.push(seed);
        while let Some(i) = stack.pop() {
            for j in g.neighbors4(i) {
                if navigable[j] && label[j] == u32::MAX {
                    label[j] = next;
                    stack.push(j);
                }
            }
        }
        next += 1;
    }
    label
}

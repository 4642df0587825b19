//! Geometry of a regular 2D grid over the floor plane: cell (row, col) covers
//! `[origin.x + col * cell, origin.x + (col + 1) * cell) x [origin.y + row * cell, ...)` (m).

use glam::Vec2;

/// A grid's placement in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridGeometry {
    /// World position of the corner of cell (0, 0), m.
    pub origin: Vec2,
    /// Cell edge, m.
    pub cell: f32,
    /// Rows (y direction).
    pub rows: usize,
    /// Columns (x direction).
    pub cols: usize,
}

impl GridGeometry {
    /// Number of cells.
    pub fn len(&self) -> usize {
        self.rows * self.cols
    }

    /// Whether the grid has no cells.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat index of (row, col).
    #[inline]
    pub fn index(&self, row: usize, col: usize) -> usize {
        row * self.cols + col
    }

    /// The cell containing world point `p`, if inside the grid.
    #[inline]
    pub fn cell_of(&self, p: Vec2) -> Option<(usize, usize)> {
        let q = (p - self.origin) / self.cell;
        if q.x < 0.0 || q.y < 0.0 {
            return None;
        }
        let (col, row) = (q.x as usize, q.y as usize);
        (row < self.rows && col < self.cols).then_some((row, col))
    }

    /// World position of the centre of (row, col), m.
    #[inline]
    pub fn center(&self, row: usize, col: usize) -> Vec2 {
        self.origin + Vec2::new(col as f32 + 0.5, row as f32 + 0.5) * self.cell
    }

    /// The 4-neighbours of a cell that lie inside the grid.
    #[inline]
    pub fn neighbors4(&self, i: usize) -> impl Iterator<Item = usize> + use<> {
        let (r, c, rows, cols) = (i / self.cols, i % self.cols, self.rows, self.cols);
        let up = (r + 1 < rows).then_some(i + cols);
        let down = (r > 0).then(|| i - cols);
        let right = (c + 1 < cols).then_some(i + 1);
        let left = (c > 0).then(|| i - 1);
        [up, down, right, left].into_iter().flatten()
    }
}

//! Grid numerics shared by the simulator (navigable grid, geodesic fields) and the mapper
//! (planner): grid geometry, an exact Euclidean distance transform, disk dilation (and a cache of
//! its results), fast marching, a cheap proof that a cell is cut off from the seeds, and scans for
//! the cells that pass a test.

mod cell_scan;
mod cut_off;
mod dilation_cache;
mod disk_dilation;
mod distance_transform;
mod fast_marching;
mod grid;

pub use cell_scan::push_cells_where;
pub use cut_off::CutOffCheck;
pub use dilation_cache::DilationCache;
pub use disk_dilation::DiskDilation;
pub use distance_transform::distance_to_blocked;
pub use fast_marching::{FastMarching, Seed};
pub use grid::GridGeometry;

//! Grid numerics shared by the simulator (navigable grid, geodesic fields) and the mapper
//! (planner): grid geometry, an exact Euclidean distance transform, disk dilation and
//! fast marching.

mod disk_dilation;
mod distance_transform;
mod fast_marching;
mod grid;

pub use disk_dilation::DiskDilation;
pub use distance_transform::distance_to_blocked;
pub use fast_marching::{FastMarching, Seed};
pub use grid::GridGeometry;

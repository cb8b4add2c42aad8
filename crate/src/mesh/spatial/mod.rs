//! Spatial indexes: a kd-tree over points (nearest and k nearest neighbours) and a bounding-volume
//! hierarchy over triangles (closest point on the surface, nearest hit of a line). Builds and
//! queries are iterative (no recursion, so 1M triangles cannot overflow the wasm stack), and every
//! query breaks ties by index, so results never depend on traversal order.

mod bvh;
mod closest;
mod kdtree;
mod order;
mod query;

pub use bvh::{LineHit, SurfacePoint, TriangleBvh};
pub use closest::{closest_point_on_triangle, line_triangle};
pub use kdtree::KdTree;
pub use order::spatial_order;

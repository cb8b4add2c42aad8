//! Triangle meshes and what is computed on their geometry and connectivity alone: the raw mesh a
//! file gives and the welded, canonical mesh every computation runs on; adjacency, edges,
//! normals and the umbrella Laplacian; the partition into patches; the proxy of a mesh too big
//! to decompose whole; spatial indexes (kd-tree, BVH, closest points); the distortion measures.
//!
//! May use: `numeric`, `error`. Knows no file format, key or scheme.

mod adjacency;
mod edges;
mod geometry;
mod grid;
pub mod laplacian;
pub mod metrics;
pub mod partition;
pub mod predictable;
mod proxy;
mod raw;
pub mod spatial;
mod weld;

pub use adjacency::{Adjacency, VertexFaces};
pub use edges::EdgeTopology;
pub use geometry::{bbox_diagonal, centroid, face_normals, vertex_normals};
pub use grid::Reduction;
pub use proxy::{reduce, weld_or_reduce, weld_or_reduce_as, PROXY_VERTICES, REDUCE_ABOVE};
pub use raw::RawMesh;
pub use weld::{numbering_along, Structure, WeldedMesh, NUMBERING_DIRECTION, UNREFERENCED};

//! The spectral side of a mesh: each patch's Laplacian eigenbasis (computed here or, packed as a
//! job, by a worker) and the model that holds a welded mesh with its partition and bases, built
//! once and shared by every scheme.
//!
//! May use: `mesh`, `numeric`, `error`. Knows no key, scheme or file.

mod basis;
mod job;
mod model;

pub use basis::{local_graph, sqrt_degrees, PatchBasis, LANCZOS_MAX_SHARE};
pub use job::PatchJob;
pub use model::{Harmonics, Model, ModelPlan, DEFAULT_PATCH_SIZE};

//! meshmark: invisible, robust watermarks for 3D triangle meshes by spectral decomposition.
//! Pure Rust, compiled natively and to WebAssembly; every front (app, npm library, CLI) runs this core.

pub mod attack;
pub mod blind;
pub mod buckets;
pub mod classic;
pub mod code;
pub mod correspond;
pub mod error;
pub mod formats;
pub mod heap;
pub mod key;
pub mod lanczos;
pub mod lanes;
pub mod mesh;
pub mod metrics;
pub mod minmax;
pub mod model;
pub mod partition;
pub mod payload;
pub mod pipeline;
pub mod profile;
pub mod register;
pub mod resample;
pub mod robust;
pub mod sparse_ldl;
pub mod spatial;
pub mod spectral;
pub mod tridiagonal;
pub mod wasm;

pub use error::{MeshmarkError, Result};

//! meshmark: invisible, robust watermarks for 3D triangle meshes by spectral decomposition.
//! Pure Rust, compiled natively and to WebAssembly; every front (app, npm library, CLI) runs this core.

pub mod attack;
pub mod error;
pub mod io;
pub mod mesh;
pub mod numeric;
pub mod pipeline;
pub mod schemes;
pub mod spectral;
pub mod verify;
pub mod wasm;

pub use error::{MeshmarkError, Result};

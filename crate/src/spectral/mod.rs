//! Spectral bases.
mod basis;
mod model;
pub use basis::*;
pub use model::*;

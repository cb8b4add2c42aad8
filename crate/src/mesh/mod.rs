//! Meshes.
pub mod metrics;
pub mod partition;
pub mod spatial;
mod weld;
pub use weld::*;

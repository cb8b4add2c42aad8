//! Wasm.
mod prepared;
pub use prepared::*;

//! Robust.
pub mod blind;
mod informed;
pub use informed::*;

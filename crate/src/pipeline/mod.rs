//! Pipeline.
mod extract;
mod heap;
pub mod profile;
pub use extract::*;

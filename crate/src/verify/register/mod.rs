//! Register.
mod reference;
pub use reference::*;

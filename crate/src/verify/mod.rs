//! Informed verification's geometry: registering a suspect onto the original from any pose,
//! resampling it at the original's vertices (so the original's partition and bases apply to any
//! remeshed or cropped copy), the places inside a bigger suspect worth reading on their own
//! (and the copies a tool joined side by side into one part), and
//! the nearest-vertex correspondence the classic scheme reads.
//!
//! May use: `schemes`, `spectral`, `mesh`, `numeric`, `error`. Knows no file format.

pub mod copies;
pub mod correspond;
pub mod pieces;
pub mod register;
pub mod resample;

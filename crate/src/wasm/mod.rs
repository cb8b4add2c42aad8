//! The WebAssembly surface every JS front calls (app, library, CLI, workers): thin wrappers over
//! [`crate::pipeline`]. Meshes and files cross as bytes or flat arrays, reports as JSON text; every
//! error becomes a JS exception `"[CODE] message"`, never a trap.
//!
//! May use: `pipeline`, and for the tools beside it `attack`, `spectral` (a worker's patch job),
//! `schemes` (a recipient's payload), `io`, `mesh`, `error`. Nothing in the core uses this.

mod arrays;
mod boundary;
mod files;
mod outputs;
mod prepared;
mod tools;
mod trace;

pub use arrays::{embed_mesh, extract_mesh, solve_patch_job};
pub use boundary::ProgressCallback;
pub use files::{embed_file, extract_file};
pub use outputs::{FileOutput, MeshOutput};
pub use prepared::PreparedModel;
pub use tools::{attack_file, attack_suite, profile_file, version};
pub use trace::{recipient_message, trace_recipients};

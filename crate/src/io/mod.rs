//! Mesh files: detect a file's format (extension, then content), read it into a
//! [`RawMesh`](crate::mesh::RawMesh), and write it back with only vertex positions changed, every
//! other byte kept; or write a mesh as a new file. One submodule per format; `common` holds the shared
//! tokenizer, number text and edit list.
//!
//! May use: `mesh`, `numeric`, `error`. Nothing below uses a file format.

mod common;
mod document;
pub mod fresh;
pub mod gltf;
mod kind;
pub mod obj;
pub mod off;
pub mod ply;
pub mod stl;
pub mod threemf;

#[cfg(test)]
pub(crate) mod fixtures;
#[cfg(test)]
mod tests;

pub use common::Part;
pub use document::{read, read_set, read_set_owned, Document};
pub use gltf::OutputFile;
pub use kind::{detect, FormatKind};

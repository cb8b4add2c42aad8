//! Numerics that know nothing about meshes: vector and small-matrix arithmetic, similarity
//! transforms, small dense and sparse solvers, the Lanczos eigensolver and its two-lane SIMD
//! kernels, seeded random streams, and grouping by integer keys.
//!
//! May use: `error` only. Everything above builds on this; nothing here knows what a mesh is.

pub mod buckets;
pub mod dense;
pub mod lanczos;
pub mod lanes;
pub mod mat3;
pub mod minmax;
pub mod random;
pub mod similarity;
pub mod sparse_ldl;
pub mod tridiagonal;
pub mod vec3;

//! Numerics that know nothing about meshes.
pub mod buckets;
pub mod lanczos;
pub mod lanes;
pub mod minmax;
pub mod sparse_ldl;
pub mod tridiagonal;

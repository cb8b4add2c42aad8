//! Verify.
pub mod correspond;
pub mod register;
pub mod resample;

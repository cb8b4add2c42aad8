//! Schemes.
pub mod classic;
pub mod code;
pub mod key;
pub mod payload;
pub mod robust;

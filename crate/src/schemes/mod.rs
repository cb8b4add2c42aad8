//! The watermarking schemes and what they share: secret keys and their streams, the 64-bit
//! payload and the statistics of a verdict, the convolutional code, the seed's `classic` scheme
//! and the default `robust` one. A scheme turns a model, a key and a payload into marked
//! positions, and positions back into evidence.
//!
//! May use: `spectral`, `mesh`, `numeric`, `error`. Knows no file format and no registration: an
//! informed reader gets positions already on the original's vertices.

pub mod classic;
pub mod code;
pub mod key;
pub mod payload;
pub mod robust;
pub mod trace;

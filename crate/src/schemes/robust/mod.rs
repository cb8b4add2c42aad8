//! The `robust` scheme (the default), in two layers under one distortion budget. The informed
//! layer ([`informed`]) is a keyed spread-spectrum displacement along the vertex normals, shaped
//! by the lowest harmonics of each patch and carrying the payload's convolutional codeword, read
//! against the original after registration and resampling. The blind layer ([`blind`]) is
//! spread-transform dither modulation on the norms of low-harmonic coefficient triples, read from
//! a suspect alone. [`params`] holds what both layers and their readers agree on.

pub mod blind;
mod embed;
pub mod informed;
pub mod params;
pub mod radial;
pub mod unsmooth;

pub use embed::{embed, rms_displacement, RobustEmbed};

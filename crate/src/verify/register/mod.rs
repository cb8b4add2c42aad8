//! Registration of a suspect mesh onto the original: a similarity (rotation, translation, uniform
//! scale) found from any starting pose — moment (PCA) candidates over the 24 proper axis orderings
//! and signs, for the whole original and for the parts of it a plane crop could leave — refined
//! by trimmed ICP with scale against the original's BVH, with the overlap estimated, not assumed.
//!
//! Everything runs in normalised coordinates (each mesh centred on its box and scaled to unit
//! diagonal) so thresholds mean the same for every mesh. The numerical path uses only
//! `+ − × ÷ sqrt` (rotation updates are normalised quaternions, turns use exact cos/sin of
//! multiples of 45°), all IEEE-exact, so a registration should give the same bits natively and
//! in wasm (no test compares the two yet).
//!
//! Files, in the order a registration uses them: `sampling` (points to fit), `moments` (principal
//! axes and the starting poses from them), `orientation` (Horn's closed form), `icp` (trimmed
//! ICP against the original's surface), `reference` (the original prepared once, and the search).

mod icp;
mod moments;
mod options;
mod orientation;
mod reference;
mod sampling;

pub(in crate::verify) use moments::{surface_moments, Moments};
pub use options::{RegisterOptions, Registration, IN_PLACE_OVERLAP, IN_PLACE_RMS};
pub use reference::{register, Reference};

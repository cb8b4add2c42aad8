//! The robust scheme's parameters, the ones its layers and their readers agree on: the default
//! strength and each layer's share of it, and which harmonics of a patch each layer uses.

use crate::schemes::payload::PAYLOAD_BITS;

/// Default strength: the RMS displacement in % of the bounding-box diagonal.
pub const DEFAULT_STRENGTH: f64 = 0.0085;

/// Share of the distortion energy (MRMS²) spent on the radial layer ([`super::radial`]). The
/// other two layers share the rest as they shared the whole of the former default strength,
/// 0.008 %: `0.0085² · (1 − 0.114) ≈ 0.008²`, so they spend what they did. At 0.29 (a default
/// of 0.0095 %) the radial layer's moves, a fine noise to the others, cost cells of the
/// robustness table that were at 0 (noise 0.05 % blind on the cow, quantization 9 informed on
/// DamagedHelmet).
pub const RADIAL_SHARE: f64 = 0.114;

/// Share of what the radial layer leaves (MRMS²) spent on the spectral blind layer; the
/// informed layer gets the rest.
pub const BLIND_SHARE: f64 = 0.4;

/// Lowest harmonics per patch that carry the mark (k = 1..=HARMONICS; k = 0 is the patch's
/// position). Small meshes use more, so every bit still gets enough carriers.
pub const HARMONICS: usize = 40;

/// Carriers wanted per payload bit before the band is widened on small meshes.
const CARRIERS_PER_BIT: usize = 16;

/// Carrier band of a patch of `n` vertices in a mesh of `patches` patches: the lowest
/// [`HARMONICS`], widened on small meshes so every bit gets about `CARRIERS_PER_BIT` (16), and never
/// more than a quarter of the patch's spectrum, which keeps the mark smooth.
pub fn band(n: usize, patches: usize) -> usize {
    let want = (CARRIERS_PER_BIT * PAYLOAD_BITS).div_ceil(patches.max(1));
    HARMONICS.max(want).min(n.saturating_sub(1) / 4)
}

/// Harmonics the scheme needs from a patch: its band, the blind layer's, the DC term, and one
/// beyond the blind band, which tells whether the band's last eigenvalue is repeated (the blind
/// layer then reads its whole eigenspace).
pub fn harmonics_needed(n: usize, patches: usize) -> usize {
    band(n, patches).max(blind_band(n) + 1) + 1
}

/// Harmonics per patch whose norms carry the blind layer (k = 1..=BAND).
pub const BAND: usize = 40;

/// Harmonics of a patch of `n` vertices whose norms carry the blind layer (at most a quarter
/// of its spectrum, as the informed band).
pub fn blind_band(n: usize) -> usize {
    BAND.min(n.saturating_sub(1) / 4)
}

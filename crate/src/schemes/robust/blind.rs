//! The `robust` scheme's blind layer: spread-transform dither modulation (STDM) on the norms of
//! the low-harmonic coefficient triples of each patch. Triple norms do not change under rotation
//! or translation, dividing by the mesh's own scale removes uniform scaling, and the structural
//! partition gives a connectivity-preserving copy the very same bases, so a suspect alone suffices.

use super::params::{blind_band, BLIND_SHARE, DEFAULT_STRENGTH};
use crate::mesh::centroid;
use crate::schemes::key::Key;
use crate::schemes::payload::{bit, PAYLOAD_BITS};
use crate::spectral::Model;

/// One feature: a patch harmonic, the bit it serves and its keyed projection weight (±1).
#[derive(Debug, Clone, Copy)]
struct Feature {
    patch: usize,
    k: usize,
    weight: f64,
}

/// The features of each payload bit, keyed.
fn assignment(model: &Model, key: &Key) -> Vec<Vec<Feature>> {
    let perm = key.permutation(PAYLOAD_BITS);
    let mut signs = key.stream("blind/weights", 0);
    let mut bits: Vec<Vec<Feature>> = vec![Vec::new(); PAYLOAD_BITS];
    let mut counter = 0usize;
    for (p, b) in model.bases.iter().enumerate() {
        let band = blind_band(b.len());
        for k in 1..=band {
            bits[perm[counter % PAYLOAD_BITS]].push(Feature { patch: p, k, weight: signs.sign() });
            counter += 1;
        }
    }
    bits
}

/// The mesh's own scale: RMS distance of its vertices to their centroid.
pub fn scale_of(positions: &[[f64; 3]]) -> f64 {
    let n = positions.len().max(1) as f64;
    let c = centroid(positions);
    (positions.iter().map(|p| crate::numeric::vec3::dist2(*p, c)).sum::<f64>() / n).sqrt()
}

fn norm3(c: &[f64; 3]) -> f64 {
    (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()
}

/// Keyed dither of each bit's quantizer, in units of the step.
fn dithers(key: &Key) -> Vec<f64> {
    let mut s = key.stream("blind/dither", 0);
    (0..PAYLOAD_BITS).map(|_| s.unit()).collect()
}

/// Quantizer levels the reader tries: step = base · 2^(level/2).
pub const LEVELS: std::ops::RangeInclusive<i32> = -12..=12;

/// The quantization step of `level`, in units of the mesh's scale. Level 0 spends an RMS
/// displacement of 1/1000 of the scale: each bit's change is uniform in ±Δ/2 and a coefficient
/// change δ moves the patch's vertices by about δ/√(mean degree) in RMS. Only connectivity
/// (vertex and edge counts) enters, so a suspect gives the embedder's step.
fn step(model: &Model, level: i32) -> f64 {
    let v = model.mesh.vertex_count() as f64;
    let mean_degree = model.adjacency.neighbors.len() as f64 / v.max(1.0);
    let base = (12.0 * mean_degree * v / PAYLOAD_BITS as f64).sqrt() * 1e-3;
    base * 2f64.powf(level as f64 / 2.0)
}

/// Typical ratio of a mesh's bounding-box diagonal to its RMS radius (2√3 for a ball or a cube).
const DIAGONAL_PER_SCALE: f64 = 3.46;

/// The level the robust scheme uses at `strength` (RMS displacement in % of the diagonal): the
/// largest whose RMS displacement stays within the blind layer's share of it, on a mesh of
/// typical proportions. A function of the strength alone, so a reader knows the default's level.
pub fn level_for_strength(strength: f64) -> i32 {
    let ratio = BLIND_SHARE.sqrt() * strength / 100.0 * DIAGONAL_PER_SCALE / 1e-3;
    if ratio <= 0.0 {
        return *LEVELS.start();
    }
    ((2.0 * ratio.log2()).floor() as i32).clamp(*LEVELS.start(), *LEVELS.end())
}

/// Band coefficients of every patch for the given positions (welded order).
fn all_band_coefficients(model: &Model, positions: &[[f64; 3]]) -> Vec<Vec<[f64; 3]>> {
    model
        .bases
        .iter()
        .enumerate()
        .map(|(p, b)| band_coefficients(b, &model.patch_coords(p, positions), blind_band(b.len())))
        .collect()
}

/// Projections of each bit's features from the patches' band coefficients, after undoing a
/// Laplacian smoothing of strength `t` (λ·iterations): umbrella smoothing shrinks harmonic k of a
/// patch by about `exp(−t·μ_k)`, so each norm is scaled back by `exp(t·μ_k)` before projecting.
/// `t = 0` reads the features as they are.
fn project(model: &Model, bits: &[Vec<Feature>], coeffs: &[Vec<[f64; 3]>], scale: f64, t: f64) -> Vec<f64> {
    bits.iter()
        .map(|fs| {
            let l = (fs.len().max(1) as f64).sqrt();
            fs.iter()
                .map(|f| {
                    let grow = (t * model.bases[f.patch].eigenvalues[f.k]).exp();
                    f.weight * norm3(&coeffs[f.patch][f.k]) * grow / scale
                })
                .sum::<f64>()
                / l
        })
        .collect()
}

/// Smoothing strengths (λ·iterations) the reader tries to undo; 0 first.
pub const UNSMOOTH: &[f64] = &[0.0, 0.15, 0.3, 0.6, 0.9, 1.2, 1.5];

/// Coefficients of harmonics 0..=band only (the rest are never needed here). Out of line: called
/// once per patch, V8 replaces its baseline code after the first few, where inlined into the pass
/// over all patches it ran a large mesh's whole first pass in that code.
#[inline(never)]
fn band_coefficients(b: &crate::spectral::PatchBasis, coords: &[[f64; 3]], band: usize) -> Vec<[f64; 3]> {
    (0..=band.min(b.len().saturating_sub(1)))
        .map(|k| {
            let col = b.w.col(k);
            let mut acc = [0.0; 3];
            for (i, x) in coords.iter().enumerate() {
                let w = col[i] * b.sqrt_degree[i];
                acc[0] += w * x[0];
                acc[1] += w * x[1];
                acc[2] += w * x[2];
            }
            acc
        })
        .collect()
}

/// Embeds the blind layer into `positions` (welded order; modified in place) at quantizer `level`.
pub fn embed(model: &Model, key: &Key, payload: u64, positions: &mut [[f64; 3]], level: i32) {
    let bits = assignment(model, key);
    let scale = scale_of(positions);
    if scale == 0.0 {
        return;
    }
    let delta = step(model, level);
    let dith = dithers(key);
    // Three passes: the first moves each projection onto its lattice; the others correct what
    // the interaction of the changes (a norm is not linear in its triple) left over. The
    // coefficients are computed once: moving a patch by `E ΔC` changes them by exactly `ΔC`
    // (the basis is orthonormal), so each pass adds its changes instead of projecting again.
    // For the same reason the positions move once, by `E` times the changes of all passes: on a
    // large mesh the bases do not fit in cache, and moving the positions after every pass read
    // the bases three times.
    let mut coeffs = all_band_coefficients(model, positions);
    let mut moved: Vec<Vec<(usize, [f64; 3])>> = vec![Vec::new(); model.bases.len()];
    for _ in 0..3 {
        let u = project(model, &bits, &coeffs, scale, 0.0);
        let mut changes: Vec<Vec<(usize, [f64; 3])>> = vec![Vec::new(); model.bases.len()];
        for (b, fs) in bits.iter().enumerate() {
            if fs.is_empty() {
                continue;
            }
            let offset = (dith[b] + if bit(payload, b) { 0.5 } else { 0.0 }) * delta;
            let target = ((u[b] - offset) / delta).round() * delta + offset;
            let eps = target - u[b];
            let l = (fs.len() as f64).sqrt();
            for f in fs {
                let c = coeffs[f.patch][f.k];
                let r = norm3(&c);
                if r == 0.0 {
                    continue;
                }
                let dr = eps * f.weight / l * scale;
                changes[f.patch].push((f.k, [c[0] / r * dr, c[1] / r * dr, c[2] / r * dr]));
            }
        }
        for (p, ch) in changes.iter().enumerate() {
            for &(k, dc) in ch {
                for a in 0..3 {
                    coeffs[p][k][a] += dc[a];
                }
                match moved[p].iter_mut().find(|(j, _)| *j == k) {
                    Some((_, total)) => (0..3).for_each(|a| total[a] += dc[a]),
                    None => moved[p].push((k, dc)),
                }
            }
        }
    }
    for (p, ch) in moved.iter().enumerate() {
        if ch.is_empty() {
            continue;
        }
        let basis = &model.bases[p];
        let d = basis.synthesize_delta(ch);
        for (i, &v) in basis.vertices.iter().enumerate() {
            for k in 0..3 {
                positions[v as usize][k] += d[i][k];
            }
        }
    }
}

/// What the blind layer reads.
#[derive(Debug, Clone)]
pub struct BlindRead {
    /// The payload read.
    pub payload: u64,
    /// Distance of each bit's projection to its nearest lattice, in quarter steps (0 = on it,
    /// 1 = halfway to the other lattice).
    pub offsets: Vec<f64>,
    /// Features read.
    pub features: usize,
    /// The prior weight of the quantizer level and unsmoothing this reading was taken at, among
    /// all the reader tried: a bound on one candidate at the chosen reading pays `1 / weight`.
    pub prior_weight: f64,
    /// The soft values (see [`BlindRead::soft`]) at the default reading (the default strength's
    /// level, no unsmoothing), whichever reading was chosen: where several copies were averaged
    /// the bits they differ on sit between the lattices, and the choice can miss the reading
    /// that holds the ones they share. Empty on a reading built by hand.
    pub default_soft: Vec<f64>,
}

impl BlindRead {
    /// The soft value of each payload bit, positive towards the lattice of a 1: `±(1 − offset)`.
    pub fn soft(&self) -> Vec<f64> {
        self.offsets
            .iter()
            .enumerate()
            .map(|(b, &o)| if crate::schemes::payload::bit(self.payload, b) { 1.0 - o } else { o - 1.0 })
            .collect()
    }

    /// `ln` of an upper bound on the chance that an unmarked mesh or a wrong key lands this close
    /// to the lattices: with a uniformly random dither each offset is uniform on [0, 1] and
    /// independent, so by Chernoff `P(Σ offsets ≤ s) ≤ min_θ e^{θs} ((1 − e^{−θ})/θ)^64`.
    pub fn ln_p_value(&self) -> f64 {
        let s: f64 = self.offsets.iter().sum();
        let n = self.offsets.len() as f64;
        if s >= n / 2.0 {
            return 0.0;
        }
        let f = |theta: f64| theta * s + n * ((1.0 - (-theta).exp()) / theta).ln();
        // f is convex in θ; golden-section search on a wide bracket.
        let (mut a, mut b) = (1e-6f64, 1e6f64);
        let (mut la, mut lb) = (a.ln(), b.ln());
        for _ in 0..200 {
            let m1 = la + (lb - la) * 0.382;
            let m2 = la + (lb - la) * 0.618;
            if f(m1.exp()) < f(m2.exp()) {
                lb = m2;
            } else {
                la = m1;
            }
        }
        a = la.exp();
        b = lb.exp();
        f(0.5 * (a + b)).min(0.0)
    }
}

/// Reads the blind layer from a suspect's own positions (welded order of `model`, which must be
/// built from the suspect itself), trying every quantizer level; returns the level whose lattice
/// fits best, its p-value already corrected for the number of levels tried.
pub fn read(model: &Model, key: &Key, positions: &[[f64; 3]]) -> (BlindRead, i32, f64) {
    let bits = assignment(model, key);
    let scale = scale_of(positions).max(1e-300);
    let dith = dithers(key);
    // Prior weights of the candidates (they sum to one, so the correction is a union bound): half
    // on the default strength's level and half on the rest; half on no smoothing and half on the
    // rest. The likely reading pays little for the search.
    let default_level = level_for_strength(DEFAULT_STRENGTH);
    let others = (LEVELS.clone().count() - 1) as f64;
    let level_weight = |l: i32| if l == default_level { 0.5 } else { 0.5 / others };
    let smooth_weight = |i: usize| if i == 0 { 0.5 } else { 0.5 / (UNSMOOTH.len() - 1) as f64 };
    let mut best: Option<(BlindRead, i32, f64)> = None;
    let mut default_soft = Vec::new();
    let coeffs = all_band_coefficients(model, positions);
    for (ti, &t) in UNSMOOTH.iter().enumerate() {
        let u = project(model, &bits, &coeffs, scale, t);
        for level in LEVELS {
            let delta = step(model, level);
            let mut value = 0u64;
            let mut offsets = Vec::with_capacity(PAYLOAD_BITS);
            for b in 0..PAYLOAD_BITS {
                let dist = |o: f64| {
                    let off = (dith[b] + o) * delta;
                    let t = (u[b] - off) / delta;
                    (t - t.round()).abs() * delta
                };
                let (d0, d1) = (dist(0.0), dist(0.5));
                if d1 < d0 {
                    value |= 1u64 << (63 - b);
                }
                offsets.push(4.0 * d0.min(d1) / delta);
            }
            let prior_weight = level_weight(level) * smooth_weight(ti);
            let r = BlindRead {
                payload: value,
                offsets,
                features: bits.iter().map(|f| f.len()).sum(),
                prior_weight,
                default_soft: Vec::new(),
            };
            if ti == 0 && level == default_level {
                default_soft = r.soft();
            }
            let lp = r.ln_p_value() - prior_weight.ln();
            if best.as_ref().is_none_or(|b| lp < b.2) {
                best = Some((r, level, lp.min(0.0)));
            }
        }
    }
    let mut best = best.expect("at least one level");
    best.0.default_soft = default_soft;
    best
}

//! The `robust` scheme's blind layer: spread-transform dither modulation (STDM) on the norms of
//! the low-harmonic coefficient triples of each patch. Triple norms do not change under rotation
//! or translation, dividing by the mesh's own scale removes uniform scaling, and the structural
//! partition gives a connectivity-preserving copy the very same bases, so a suspect alone suffices.
//! Harmonics that share an eigenvalue (a ring- or tube-shaped patch has pairs) are read through
//! the norm of their whole eigenspace, the only part of them that does not depend on numbering.

use super::params::{blind_band, BLIND_SHARE, DEFAULT_STRENGTH, RADIAL_SHARE};
use super::{radial, unsmooth};
use crate::mesh::centroid;
use crate::schemes::key::Key;
use crate::schemes::payload::{bit, uniform_offsets_ln_p, DETECTION_P, PAYLOAD_BITS};
use crate::spectral::{Model, PatchBasis};

/// One feature: a patch harmonic, the bit it serves and its keyed projection weight (±1).
#[derive(Debug, Clone, Copy)]
struct Feature {
    patch: usize,
    k: usize,
    weight: f64,
}

/// The features of each payload bit, keyed, dealt out over the model's patches in `order` (its
/// own order on the embedder's side; see [`Model::turned_orders`] for the others).
fn assignment(model: &Model, key: &Key, order: &[usize]) -> Vec<Vec<Feature>> {
    let perm = key.permutation(PAYLOAD_BITS);
    let mut signs = key.stream("blind/weights", 0);
    let mut bits: Vec<Vec<Feature>> = vec![Vec::new(); PAYLOAD_BITS];
    let mut counter = 0usize;
    for &p in order {
        let band = blind_band(model.bases[p].len());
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

/// Relative gap under which two eigenvalues of a patch are one (a symmetry of the patch's graph
/// repeats them). Exact repeats measure 1e-13 apart; a nearly symmetric patch (Lantern's tubes)
/// has pairs from 5e-10 to 7e-5 apart, and below about 1e-6 Lanczos resolves their vectors only
/// to its tolerance divided by the gap, so those are read as one space too.
const EIGENSPACE_GAP: f64 = 1e-6;

/// For harmonic `k` of a patch, the harmonics `lo..hi` of its eigenspace, as far as they were
/// computed. Within a repeated eigenvalue the basis is any rotation of the eigenspace (Lanczos
/// picks one by the vertex numbering, which a mark or a re-export changes), so only the norm of
/// the whole space is a feature a copy shares.
fn eigenspace(eigenvalues: &[f64], k: usize) -> (usize, usize) {
    let same = |a: f64, b: f64| (b - a).abs() <= EIGENSPACE_GAP * b.abs().max(a.abs());
    let mut lo = k;
    while lo > 1 && same(eigenvalues[lo - 1], eigenvalues[lo]) {
        lo -= 1;
    }
    let mut hi = k + 1;
    while hi < eigenvalues.len() && same(eigenvalues[hi - 1], eigenvalues[hi]) {
        hi += 1;
    }
    (lo, hi)
}

/// How a feature's value is read: per harmonic, as the first releases did, or per eigenspace.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Features {
    /// `‖c_k‖`, whatever the eigenvalue's multiplicity (marks made before eigenspaces).
    PerHarmonic,
    /// `√(Σ_j ‖c_j‖² / m)` over the `m` harmonics of `k`'s eigenspace; `‖c_k‖` where the
    /// eigenvalue is simple.
    PerEigenspace,
}

/// The value of harmonic `k`'s feature in patch coefficients `c`.
fn feature_value(eigenvalues: &[f64], c: &[[f64; 3]], k: usize, how: Features) -> f64 {
    let (lo, hi) = match how {
        Features::PerHarmonic => (k, k + 1),
        Features::PerEigenspace => eigenspace(eigenvalues, k),
    };
    let hi = hi.min(c.len());
    if hi - lo == 1 {
        return norm3(&c[k]);
    }
    (c[lo..hi].iter().map(|x| x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sum::<f64>() / (hi - lo) as f64).sqrt()
}

/// Whether any patch's blind band holds a repeated eigenvalue.
fn has_repeats(model: &Model) -> bool {
    model.bases.iter().any(|b| {
        (1..=blind_band(b.len()).min(b.harmonics().saturating_sub(1)))
            .any(|k| eigenspace(&b.eigenvalues, k) != (k, k + 1))
    })
}

/// Keyed dither of each bit's quantizer, in units of the step.
fn dithers(key: &Key) -> Vec<f64> {
    let mut s = key.stream("blind/dither", 0);
    (0..PAYLOAD_BITS).map(|_| s.unit()).collect()
}

/// Embedding passes on a mesh with repeated eigenvalues (see [`embed`]).
const REPEATS_PASSES: usize = 8;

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
/// largest whose RMS displacement stays within the blind layer's share of it (of what the radial
/// layer leaves), on a mesh of typical proportions. A function of the strength alone, so a
/// reader knows the default's level.
pub fn level_for_strength(strength: f64) -> i32 {
    let ratio = (BLIND_SHARE * (1.0 - RADIAL_SHARE)).sqrt() * strength / 100.0 * DIAGONAL_PER_SCALE / 1e-3;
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
        .map(|(p, b)| {
            let band = blind_band(b.len());
            let last =
                if band >= 1 && band < b.eigenvalues.len() { eigenspace(&b.eigenvalues, band).1 - 1 } else { band };
            band_coefficients(b, &model.patch_coords(p, positions), last)
        })
        .collect()
}

/// Projections of each bit's features from the patches' band coefficients.
fn project(model: &Model, bits: &[Vec<Feature>], coeffs: &[Vec<[f64; 3]>], scale: f64, how: Features) -> Vec<f64> {
    bits.iter()
        .map(|fs| {
            let l = (fs.len().max(1) as f64).sqrt();
            fs.iter()
                .map(|f| {
                    let mu = &model.bases[f.patch].eigenvalues;
                    f.weight * feature_value(mu, &coeffs[f.patch], f.k, how) / scale
                })
                .sum::<f64>()
                / l
        })
        .collect()
}

/// Coefficients of harmonics 0..=band only (the rest are never needed here). Out of line: called
/// once per patch, V8 replaces its baseline code after the first few, where inlined into the pass
/// over all patches it ran a large mesh's whole first pass in that code.
#[inline(never)]
fn band_coefficients(b: &PatchBasis, coords: &[[f64; 3]], band: usize) -> Vec<[f64; 3]> {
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
    let own: Vec<usize> = (0..model.bases.len()).collect();
    let bits = assignment(model, key, &own);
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
    // the bases three times. The harmonics of a repeated eigenvalue share one value, which
    // moves by the mean of what their bits ask (the whole space scaled); the other features
    // of those bits take up the rest in later passes, so such meshes get more of them.
    let passes = if has_repeats(model) { REPEATS_PASSES } else { 3 };
    let mut coeffs = all_band_coefficients(model, positions);
    let mut moved: Vec<Vec<(usize, [f64; 3])>> = vec![Vec::new(); model.bases.len()];
    for _ in 0..passes {
        let u = project(model, &bits, &coeffs, scale, Features::PerEigenspace);
        let mut changes: Vec<Vec<(usize, [f64; 3])>> = vec![Vec::new(); model.bases.len()];
        // Requests on repeated eigenvalues, per (patch, first harmonic, end): sum and count.
        let mut shared: std::collections::BTreeMap<(usize, usize, usize), (f64, usize)> = Default::default();
        for (b, fs) in bits.iter().enumerate() {
            if fs.is_empty() {
                continue;
            }
            let offset = (dith[b] + if bit(payload, b) { 0.5 } else { 0.0 }) * delta;
            let target = ((u[b] - offset) / delta).round() * delta + offset;
            let eps = target - u[b];
            let l = (fs.len() as f64).sqrt();
            for f in fs {
                let dr = eps * f.weight / l * scale;
                let (lo, hi) = eigenspace(&model.bases[f.patch].eigenvalues, f.k);
                let hi = hi.min(coeffs[f.patch].len());
                if hi - lo > 1 {
                    let e = shared.entry((f.patch, lo, hi)).or_insert((0.0, 0));
                    e.0 += dr;
                    e.1 += 1;
                    continue;
                }
                let c = coeffs[f.patch][f.k];
                let r = norm3(&c);
                if r == 0.0 {
                    continue;
                }
                changes[f.patch].push((f.k, [c[0] / r * dr, c[1] / r * dr, c[2] / r * dr]));
            }
        }
        for (&(p, lo, hi), &(sum, count)) in &shared {
            let c = &coeffs[p];
            let v = feature_value(&model.bases[p].eigenvalues, c, lo, Features::PerEigenspace);
            if v == 0.0 {
                continue;
            }
            let grow = sum / count as f64 / v;
            for (j, x) in c.iter().enumerate().take(hi).skip(lo) {
                changes[p].push((j, [x[0] * grow, x[1] * grow, x[2] * grow]));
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
    /// to the lattices ([`uniform_offsets_ln_p`]).
    pub fn ln_p_value(&self) -> f64 {
        uniform_offsets_ln_p(&self.offsets)
    }
}

/// The prior weight of the radial layer's readings among a blind read's candidates: half (a
/// quarter in the copy's own frame, a quarter in the frame searched for), and the spectral
/// layer's readings share the other half (a quarter as the copy is, a quarter on the smoothing
/// walk).
const RADIAL_WEIGHT: f64 = 0.5;

/// The prior weight of a mesh's own patch order where a rotated copy could have others.
const OWN_ORDER_WEIGHT: f64 = 0.9;

/// A bound below which a reading of an unsmoothed candidate ends the walk back once the next
/// step reads worse: the mark is found beyond doubt, and further steps only cost time.
const FOUND_LN_P: f64 = -46.0; // ln 1e-20

/// How far a blind read searches beyond the copy as it is.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Search {
    /// Every candidate: where the copy as it is leaves a doubt, the other patch orders a turned
    /// copy can have and each step of a smoothing walked back.
    #[default]
    Full,
    /// The copy as it is only (the radial layer and the own patch order): the places of a file
    /// read after another place found the mark beyond doubt, where the search of an unmarked
    /// part (up to 256 partitions for its turned orders and 50 steps of smoothing walked back)
    /// cost seconds and could only list a further copy. Each candidate keeps the prior weight it
    /// has in a full search, so the bound stands as it is.
    AsIs,
}

/// Reads the blind layer from a suspect's own positions (welded order of `model`, which must be
/// built from the suspect itself), trying every quantizer level and, when `search` is
/// [`Search::Full`] and the copy as it is leaves a doubt, the other patch orders a turned copy
/// can have and each step of a smoothing walked back ([`unsmooth`]); returns the level whose
/// lattice fits best, its p-value already corrected for every candidate the reader could have
/// tried.
pub fn read(model: &Model, key: &Key, positions: &[[f64; 3]], search: Search) -> (BlindRead, i32, f64) {
    // A copy rotated before it was welded can have its patches in another order where colour
    // refinement leaves ties (see `Ties`): on such a mesh the model's own order is read at 0.9 of
    // the prior and every other order it can have shares the rest (at half each, the wrong
    // order of a noisy copy of the truck won over the right one, with 8 bits wrong instead of
    // 4; a rotated copy pays a few nats more). Those are looked for only
    // when the own order leaves a doubt, a bound above the detection level or a bit as near the
    // other lattice as its own (swapped patches spoil the bits they serve): the bound of a
    // reading stands whichever others were read.
    let tied = model.has_ties();
    let own_weight = if tied { OWN_ORDER_WEIGHT } else { 1.0 };
    let doubt = |r: &(BlindRead, i32, f64)| {
        search == Search::Full && (r.2 > DETECTION_P.ln() || r.0.offsets.iter().any(|&o| o >= 0.5))
    };
    let own: Vec<usize> = (0..model.bases.len()).collect();
    // Half the prior on the positions as they are, half shared by every step back of every
    // border mode: the likely reading pays little for the search.
    let as_is_weight = 0.25;
    // The radial layer ([`radial`]) takes the other half: cheap to read, and where it finds
    // the mark beyond doubt (an untouched or re-exported copy) no other order or step of a
    // walk is tried (the spectral layer's reading of the copy as it is, which gives the soft
    // values reported, always is). A proxy carries no radial layer (its vertices are cell
    // means).
    let radial_read = if model.mesh.reduction().is_none() {
        radial::read(key, positions, &model.mesh.triangles, RADIAL_WEIGHT / 2.0).map(radial_candidate)
    } else {
        None
    };
    let coeffs = all_band_coefficients(model, positions);
    let scale = scale_of(positions).max(1e-300);
    let mut orders = vec![(Dealt::new(model, key, &own), own_weight)];
    let mut best = read_ordered(&orders[0].0, &coeffs, scale, own_weight * as_is_weight);
    let default_soft = best.0.default_soft.clone();
    // The radial reading's empty bits are taken from the spectral reading of the copy as it
    // is, not left at the 0 read from nothing: a marked Spot under one key in about 700 read
    // back blind with one bit wrong (p 1e-56) that way. The bound does not change: those bits'
    // offsets stay 1, as far as an offset can be.
    let as_is_payload = best.0.payload;
    let take_radial = |best: &mut (BlindRead, i32, f64), (mut r, empty): ((BlindRead, i32, f64), u64)| {
        if r.2 < best.2 {
            r.0.payload = (r.0.payload & !empty) | (as_is_payload & empty);
            *best = r;
        }
    };
    if let Some(r) = radial_read {
        take_radial(&mut best, r);
    }
    // A copy that lost part of its surface (a simplification) moved its frame by a few of the
    // radial lattice's steps, and its kept vertices miss their lattices in its own: the frame
    // the mark was made in is searched for ([`radial::read_resynchronised`]) before the costlier
    // candidates below.
    if doubt(&best) && model.mesh.reduction().is_none() {
        if let Some(r) = radial::read_resynchronised(key, positions, &model.mesh.triangles, RADIAL_WEIGHT / 2.0) {
            take_radial(&mut best, radial_candidate(r));
        }
    }
    if tied && doubt(&best) {
        let others = model.turned_orders();
        let order_weight = (1.0 - OWN_ORDER_WEIGHT) / others.len().max(1) as f64;
        for order in others {
            let dealt = Dealt::new(model, key, order);
            let r = read_ordered(&dealt, &coeffs, scale, order_weight * as_is_weight);
            if r.2 < best.2 {
                best = r;
            }
            orders.push((dealt, order_weight));
        }
    }
    // A copy smoothed as a whole shrinks the features by more than a quantizer step, and
    // undoing it per patch in the spectrum (each harmonic grown by `exp(t·μ_k)`) misses what
    // the smoothing exchanged across patch borders: fandisk smoothed 5 times read with 29–31
    // bits wrong that way and with 0 after undoing the smoothing of the whole mesh. Every step
    // is read in every patch order (a turned and smoothed copy needs both; the coefficients,
    // the costly part, are shared). A proxy carries no blind layer (a copy's proxy falls on
    // other cells), so it is not walked.
    if doubt(&best) && model.mesh.reduction().is_none() {
        // The border modes (an edge topology of the whole mesh) only where a walk is taken.
        let modes = unsmooth::border_modes(&model.adjacency, &model.mesh.triangles);
        let step_weight = 0.25 / (unsmooth::STEPS * modes.len()) as f64;
        for fixed in &modes {
            let mut back = unsmooth::Unsmoothing::new(&model.adjacency, fixed, positions);
            let mut previous = f64::INFINITY;
            for _ in 0..unsmooth::STEPS {
                let x = back.step_back();
                let coeffs = all_band_coefficients(model, x);
                let scale = scale_of(x).max(1e-300);
                let mut step_best = f64::INFINITY;
                for (dealt, weight) in &orders {
                    let r = read_ordered(dealt, &coeffs, scale, weight * step_weight);
                    step_best = step_best.min(r.2);
                    if r.2 < best.2 {
                        best = r;
                    }
                }
                let worse = step_best > previous;
                previous = step_best;
                if best.2 < FOUND_LN_P && worse {
                    break;
                }
            }
            if best.2 < FOUND_LN_P {
                break;
            }
        }
    }
    best.0.default_soft = default_soft;
    best
}

/// A radial reading as a blind candidate, with the bits it read from nothing.
fn radial_candidate(r: radial::RadialRead) -> ((BlindRead, i32, f64), u64) {
    let read = BlindRead {
        payload: r.payload,
        offsets: r.offsets,
        features: PAYLOAD_BITS,
        prior_weight: r.prior_weight,
        default_soft: Vec::new(),
    };
    ((read, r.level, r.ln_p), r.empty)
}

/// What every candidate of one key and patch order shares: the features dealt out over the
/// patches in that order, the dithers, and whether marks made before eigenspace features need a
/// reading of their own.
struct Dealt<'a> {
    model: &'a Model,
    bits: Vec<Vec<Feature>>,
    dith: Vec<f64>,
    repeats: bool,
}

impl<'a> Dealt<'a> {
    fn new(model: &'a Model, key: &Key, order: &[usize]) -> Dealt<'a> {
        Dealt { model, bits: assignment(model, key, order), dith: dithers(key), repeats: has_repeats(model) }
    }
}

/// [`read`] at one candidate: the features of the patches' blind `coeffs`, dealt over them as
/// `dealt` says, divided by `scale`, read at every quantizer level; `weight` is the candidate's
/// share of the prior. The reading's `default_soft` is its default level's.
fn read_ordered(dealt: &Dealt, coeffs: &[Vec<[f64; 3]>], scale: f64, weight: f64) -> (BlindRead, i32, f64) {
    let Dealt { model, ref bits, ref dith, repeats } = *dealt;
    // Prior weights of the levels (they sum to one, so the correction is a union bound): half
    // on the default strength's level and half on the rest.
    let default_level = level_for_strength(DEFAULT_STRENGTH);
    let others = (LEVELS.clone().count() - 1) as f64;
    let level_weight = |l: i32| if l == default_level { 0.5 } else { 0.5 / others };
    let mut best: Option<(BlindRead, i32, f64)> = None;
    let mut default_soft = Vec::new();
    // Where an eigenvalue repeats, marks made before eigenspace features are read per harmonic
    // too, at half the prior; elsewhere the two readings are one.
    let readings: &[(Features, f64)] = if repeats {
        &[(Features::PerEigenspace, 0.5), (Features::PerHarmonic, 0.5)]
    } else {
        &[(Features::PerEigenspace, 1.0)]
    };
    // The smallest sum of offsets read so far at each prior weight.
    let mut smallest: Vec<(f64, f64)> = Vec::with_capacity(2);
    for &(how, how_weight) in readings {
        let u = project(model, bits, coeffs, scale, how);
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
            let prior_weight = weight * how_weight * level_weight(level);
            let r = BlindRead {
                payload: value,
                offsets,
                features: bits.iter().map(|f| f.len()).sum(),
                prior_weight,
                default_soft: Vec::new(),
            };
            if level == default_level && how == Features::PerEigenspace {
                default_soft = r.soft();
            }
            // The bound grows with the sum of the offsets, so a candidate of a prior weight
            // already read with a smaller sum cannot win: its bound (a search over θ) is not
            // worked out. At every step of a smoothing walk, in every patch order, that search
            // was most of a blind read's time.
            let sum: f64 = r.offsets.iter().sum();
            match smallest.iter_mut().find(|(w, _)| *w == prior_weight) {
                Some((_, least)) if sum >= *least => continue,
                Some((_, least)) => *least = sum,
                None => smallest.push((prior_weight, sum)),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeated_eigenvalues_form_one_eigenspace() {
        let mu = [0.0, 0.1, 0.2, 0.2 * (1.0 + 1e-13), 0.2 * (1.0 - 1e-13), 0.3, 0.3 * (1.0 + 1e-4)];
        assert_eq!(eigenspace(&mu, 1), (1, 2));
        assert_eq!(eigenspace(&mu, 2), (2, 5));
        assert_eq!(eigenspace(&mu, 4), (2, 5));
        // Close but distinct (1e-4 apart) eigenvalues are their own spaces.
        assert_eq!(eigenspace(&mu, 5), (5, 6));
        // The space reaches as far as the computed harmonics do.
        assert_eq!(eigenspace(&[0.0, 0.5, 0.5], 1), (1, 3));
    }

    #[test]
    fn an_eigenspace_feature_does_not_depend_on_the_basis_chosen_in_it() {
        let mu = [0.0, 0.4, 0.4, 0.9];
        let c = [[0.0; 3], [1.0, -2.0, 0.5], [0.3, 0.7, -1.1], [2.0, 0.0, 0.0]];
        // Another orthonormal basis of the repeated eigenvalue's space: the triples rotate.
        let (s, k) = (0.6f64, 0.8f64);
        let mut r = c;
        for a in 0..3 {
            r[1][a] = k * c[1][a] + s * c[2][a];
            r[2][a] = -s * c[1][a] + k * c[2][a];
        }
        for h in [1, 2] {
            let (x, y) = (
                feature_value(&mu, &c, h, Features::PerEigenspace),
                feature_value(&mu, &r, h, Features::PerEigenspace),
            );
            assert!((x - y).abs() < 1e-12, "{x} vs {y}");
            assert!(
                (feature_value(&mu, &c, h, Features::PerHarmonic) - feature_value(&mu, &r, h, Features::PerHarmonic))
                    .abs()
                    > 0.1
            );
        }
        // A simple eigenvalue reads as its triple's norm, as marks made before eigenspaces do.
        assert_eq!(feature_value(&mu, &c, 3, Features::PerEigenspace), 2.0);
    }
}

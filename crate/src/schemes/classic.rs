//! The `classic` scheme, the seed's (Cayre et al. 2003 as the BSc project built it): carriers are
//! the coefficient triples whose power is below the strength percentile of their patch, each
//! carries payload bit (k mod 64) through the triple rule, and extraction majority-votes.
//! Two additions keep it honest: a keyed whitening of each carrier's bit (so a wrong key reads
//! noise, not a permutation of the payload), and an embed loop that also marks coefficients the
//! extractor's recomputed percentile will pick, so an unattacked copy reads back exactly.

use crate::error::{MeshmarkError, Result};
use crate::schemes::key::Key;
use crate::schemes::payload::{bit, Tally, PAYLOAD_BITS};
use crate::spectral::Model;

/// The strengths an extractor tries when it is not told the strength (the embed default is the
/// smallest of these that gives every payload bit enough carriers).
pub const STRENGTH_GRID: &[f64] = &[0.01, 0.02, 0.03, 0.05, 0.07, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4, 0.5];

/// Carriers each payload bit needs at the default strength.
pub const MIN_VOTES_PER_BIT: usize = 3;

const GUARD_ROUNDS: usize = 8;

/// Power of a coefficient triple.
fn power(c: &[f64; 3]) -> f64 {
    c[0] * c[0] + c[1] * c[1] + c[2] * c[2]
}

/// Carriers of one patch: frequencies whose power lies strictly below the `strength` percentile
/// of the patch's powers (linear interpolation between ranks, as numpy's percentile, so
/// `ceil(strength · (n − 1))` of them), the DC term (k = 0, the patch's position) excluded;
/// ascending frequency order.
pub fn carriers(coeffs: &[[f64; 3]], strength: f64) -> Vec<usize> {
    let n = coeffs.len();
    let count = ((strength * n.saturating_sub(1) as f64).ceil().max(0.0) as usize).min(n);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| power(&coeffs[a]).total_cmp(&power(&coeffs[b])).then(a.cmp(&b)));
    let mut out: Vec<usize> = order.into_iter().take(count).filter(|&k| k != 0).collect();
    out.sort_unstable();
    out
}

/// Sorted axes of a triple: (min, intermediate, max), ties by axis number.
fn order3(c: &[f64; 3]) -> [usize; 3] {
    let mut o = [0usize, 1, 2];
    o.sort_by(|&a, &b| c[a].total_cmp(&c[b]).then(a.cmp(&b)));
    o
}

/// The centre `q` of the half of [c_min, c_max] that holds c_int.
fn quarter_centre(c: &[f64; 3]) -> (usize, f64, f64, f64) {
    let [lo, mid, hi] = order3(c);
    let (cmin, cint, cmax) = (c[lo], c[mid], c[hi]);
    let m = 0.5 * (cmin + cmax);
    let (a, b) = if cint >= m { (m, cmax) } else { (cmin, m) };
    (mid, 0.5 * (a + b), a, b)
}

/// The triple rule's bit: 1 when the intermediate value lies at or above the centre of its half.
pub fn read_bit(c: &[f64; 3]) -> bool {
    let (mid, q, _, _) = quarter_centre(c);
    c[mid] >= q
}

/// Writes a bit with the triple rule: reflects the intermediate value across `q` when it is on
/// the wrong side (the seed's move; it stays inside its half, so the order of the triple holds).
pub fn write_bit(c: [f64; 3], value: bool) -> [f64; 3] {
    if read_bit(&c) == value {
        return c;
    }
    let (mid, q, _, _) = quarter_centre(&c);
    let mut out = c;
    out[mid] = 2.0 * q - c[mid];
    // A value at the very end of its half reflects onto the halves' border and would be read in
    // the other half; there the firm write is the only one that holds.
    if read_bit(&out) != value {
        return write_bit_firm(c, value);
    }
    out
}

/// A firmer write used when rounding left a reflected value on its decision boundary: the
/// intermediate value moves to the middle of the correct quarter.
fn write_bit_firm(c: [f64; 3], value: bool) -> [f64; 3] {
    let (mid, q, a, b) = quarter_centre(&c);
    let mut out = c;
    out[mid] = if value { 0.5 * (q + b) } else { 0.5 * (a + q) };
    out
}

/// Keyed whitening bits of patch `p`, one per frequency.
fn mask(key: &Key, p: usize, n: usize) -> Vec<bool> {
    let mut s = key.stream("classic/mask", p as u64);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let w = s.next_u64();
        for b in 0..64 {
            if out.len() < n {
                out.push((w >> b) & 1 == 1);
            }
        }
    }
    out
}

/// Spectral coefficients of every patch of the model's own mesh.
fn model_coeffs(model: &Model) -> Vec<Vec<[f64; 3]>> {
    model.bases.iter().enumerate().map(|(p, b)| b.analyze(&model.patch_coords(p, &model.mesh.positions))).collect()
}

/// Carriers each payload bit gets at `strength` (the same for every key).
fn coverage(coeffs: &[Vec<[f64; 3]>], strength: f64) -> Vec<usize> {
    let mut per_bit = vec![0usize; PAYLOAD_BITS];
    for c in coeffs {
        for k in carriers(c, strength) {
            per_bit[k % PAYLOAD_BITS] += 1;
        }
    }
    per_bit
}

/// The default strength: the smallest of [`STRENGTH_GRID`] giving every payload bit at least
/// [`MIN_VOTES_PER_BIT`] carriers; a `TooSmall` error when even the largest cannot cover all bits.
pub fn default_strength(model: &Model) -> Result<f64> {
    let coeffs = model_coeffs(model);
    let mut last = (0, 0);
    for &s in STRENGTH_GRID {
        let cov = coverage(&coeffs, s);
        if cov.iter().all(|&c| c >= MIN_VOTES_PER_BIT) {
            return Ok(s);
        }
        last = (cov.iter().sum(), cov.iter().filter(|&&c| c > 0).count());
    }
    Err(too_small(model, last.0, last.1))
}

fn too_small(model: &Model, capacity: usize, covered: usize) -> MeshmarkError {
    MeshmarkError::TooSmall {
        capacity,
        needed: PAYLOAD_BITS,
        vertices: model.mesh.vertex_count(),
        covered_bits: covered,
    }
}

/// Result of a classic embed.
#[derive(Debug, Clone)]
pub struct ClassicEmbed {
    /// New welded positions.
    pub positions: Vec<[f64; 3]>,
    /// Carriers the extractor will read.
    pub capacity: usize,
}

/// Embeds `payload` under `key` at `strength` (a fraction in (0, 1)).
pub fn embed(model: &Model, key: &Key, payload: u64, strength: f64) -> Result<ClassicEmbed> {
    if !(strength > 0.0 && strength < 1.0) {
        return Err(MeshmarkError::InvalidArgument(format!("classic strength must be in (0, 1), got {strength}")));
    }
    let perm = key.permutation(PAYLOAD_BITS);
    let mut positions = model.mesh.positions.clone();
    let mut capacity = 0;
    let mut per_bit = vec![0usize; PAYLOAD_BITS];
    for (p, basis) in model.bases.iter().enumerate() {
        let coords = model.patch_coords(p, &model.mesh.positions);
        let original = basis.analyze(&coords);
        let m = mask(key, p, basis.len());
        let want = |k: usize| bit(payload, perm[k % PAYLOAD_BITS]) ^ m[k];
        let mut coeffs = original.clone();
        let mut marked = vec![false; basis.len()];
        let mut sel = carriers(&coeffs, strength);
        capacity += sel.len();
        for &k in &sel {
            per_bit[k % PAYLOAD_BITS] += 1;
        }
        for _ in 0..GUARD_ROUNDS {
            let fresh: Vec<usize> = sel.iter().copied().filter(|&k| !marked[k]).collect();
            if fresh.is_empty() {
                break;
            }
            for k in fresh {
                coeffs[k] = write_bit(coeffs[k], want(k));
                marked[k] = true;
            }
            sel = carriers(&coeffs, strength);
        }
        let mut new_coords = apply(basis, &coords, &original, &coeffs);
        // Rounding in E·C can leave a reflected value exactly on a boundary; make those firm.
        let check = basis.analyze(&new_coords);
        let bad: Vec<usize> =
            carriers(&check, strength).into_iter().filter(|&k| read_bit(&check[k]) != want(k)).collect();
        if !bad.is_empty() {
            for k in bad {
                coeffs[k] = write_bit_firm(coeffs[k], want(k));
            }
            new_coords = apply(basis, &coords, &original, &coeffs);
        }
        for (&v, c) in basis.vertices.iter().zip(new_coords) {
            positions[v as usize] = c;
        }
    }
    if let Some(covered) = Some(per_bit.iter().filter(|&&c| c > 0).count()).filter(|&c| c < PAYLOAD_BITS) {
        return Err(too_small(model, capacity, covered));
    }
    Ok(ClassicEmbed { positions, capacity })
}

/// Coordinates after replacing `original` coefficients by `coeffs` (only changed ones move).
fn apply(
    basis: &crate::spectral::PatchBasis,
    coords: &[[f64; 3]],
    original: &[[f64; 3]],
    coeffs: &[[f64; 3]],
) -> Vec<[f64; 3]> {
    let deltas: Vec<(usize, [f64; 3])> = coeffs
        .iter()
        .zip(original)
        .enumerate()
        .filter(|(_, (a, b))| a != b)
        .map(|(k, (a, b))| (k, [a[0] - b[0], a[1] - b[1], a[2] - b[2]]))
        .collect();
    if deltas.is_empty() {
        return coords.to_vec();
    }
    let d = basis.synthesize_delta(&deltas);
    coords.iter().zip(d).map(|(c, d)| [c[0] + d[0], c[1] + d[1], c[2] + d[2]]).collect()
}

/// Result of a classic extraction.
#[derive(Debug, Clone)]
pub struct ClassicRead {
    /// Votes per payload bit (already un-permuted and un-whitened).
    pub tally: Tally,
    /// The strength whose carriers gave the strongest evidence.
    pub strength: f64,
    /// p-value, corrected for the strengths tried.
    pub p_value: f64,
}

/// Reads the mark. `suspect` holds one position per welded vertex of `model` (the suspect itself
/// for blind extraction, or the suspect mapped onto the original's vertices for informed).
/// Carriers are chosen on `model`'s own coefficients when `select_on_model` (informed: the
/// original's powers are exact), else on the suspect's. Without `strength`, every strength of
/// [`STRENGTH_GRID`] is tried and the p-value is corrected for the number tried.
pub fn extract(
    model: &Model,
    suspect: &[[f64; 3]],
    key: &Key,
    select_on_model: bool,
    strength: Option<f64>,
) -> ClassicRead {
    let perm = key.permutation(PAYLOAD_BITS);
    let masks: Vec<Vec<bool>> = model.bases.iter().enumerate().map(|(p, b)| mask(key, p, b.len())).collect();
    let read: Vec<Vec<[f64; 3]>> =
        model.bases.iter().enumerate().map(|(p, b)| b.analyze(&model.patch_coords(p, suspect))).collect();
    let select: Vec<Vec<[f64; 3]>> = if select_on_model { model_coeffs(model) } else { read.clone() };
    let grid: Vec<f64> = match strength {
        Some(s) => vec![s],
        None => STRENGTH_GRID.to_vec(),
    };
    let mut best: Option<ClassicRead> = None;
    for &s in &grid {
        let mut tally = Tally::new(PAYLOAD_BITS);
        for p in 0..model.bases.len() {
            for k in carriers(&select[p], s) {
                tally.add(perm[k % PAYLOAD_BITS], read_bit(&read[p][k]) ^ masks[p][k]);
            }
        }
        let p_value = (tally.p_value() * grid.len() as f64).min(1.0);
        if best.as_ref().is_none_or(|b| p_value < b.p_value) {
            best = Some(ClassicRead { tally, strength: s, p_value });
        }
    }
    best.expect("the strength grid is not empty")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_branches() {
        // c_int in the upper half, above its centre: reads 1.
        let c = [0.0, 0.9, 1.0];
        assert!(read_bit(&c));
        // Writing 0 reflects across q = 0.75 to 0.6, still in the upper half.
        let w = write_bit(c, false);
        assert!((w[1] - 0.6).abs() < 1e-15 && !read_bit(&w));
        // c_int in the lower half, below its centre: reads 0; writing 1 reflects across 0.25.
        let c = [1.0, 0.1, 0.0];
        assert!(!read_bit(&c));
        let w = write_bit(c, true);
        assert!((w[1] - 0.4).abs() < 1e-15 && read_bit(&w));
        // Writing the bit a triple already has changes nothing.
        assert_eq!(write_bit(c, false), c);
        // Order of the triple survives the write.
        for c in [[3.0, -1.0, 2.5], [-4.0, -3.9, 7.0], [0.2, 0.2, 0.3]] {
            for v in [false, true] {
                let w = write_bit(c, v);
                assert_eq!(read_bit(&w), v, "{c:?} -> {v}");
                assert_eq!(order3(&w), order3(&c));
            }
        }
    }

    #[test]
    fn carriers_are_lowest_powers_without_dc() {
        let coeffs = [[10.0, 0.0, 0.0], [0.1, 0.0, 0.0], [5.0, 0.0, 0.0], [0.2, 0.1, 0.0], [3.0, 3.0, 3.0]];
        assert_eq!(carriers(&coeffs, 0.4), vec![1, 3]);
        assert_eq!(carriers(&coeffs, 0.0), Vec::<usize>::new());
        let low_dc = [[0.0, 0.0, 0.0], [0.1, 0.0, 0.0], [5.0, 0.0, 0.0]];
        assert_eq!(carriers(&low_dc, 0.67), vec![1]);
    }
}

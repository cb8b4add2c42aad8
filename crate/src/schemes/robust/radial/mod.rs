//! The robust scheme's radial layer, read blind after a change of connectivity: dither
//! modulation of each vertex's distance to the surface's centroid, the bits dealt to vertices by
//! shells of that distance. The centroid, the scale and the shells are integrals over the
//! surface, not sums over vertices, and a tool that welds, splits, reorders or simplifies by
//! collapsing edges onto their ends (meshoptimizer, behind gltf-transform and gltfpack) keeps
//! the positions of the vertices it keeps, so each of them still sits on its bit's lattice.
//! Where the copy lost part of its surface, its frame moved by a few steps, and [`sync`] finds
//! the frame the mark was made in again.

pub mod sync;

pub use sync::read_resynchronised;

use super::params::{DEFAULT_STRENGTH, RADIAL_SHARE};
use crate::numeric::vec3::{cross, dot, norm, sub};
use crate::schemes::key::Key;
use crate::schemes::payload::{bit, uniform_offsets_ln_p, PAYLOAD_BITS};

/// Shells the vertices are dealt to bits by, in a keyed order (eight per bit), by their squared
/// distance to the centroid: shells [`SHELL_WIDTH`] of the spread wide, the middle one at the
/// mean, the farther vertices in the outermost. Their width follows the spread of the squared
/// distances over the surface (an exact integral, which a small change moves little), so every
/// mesh fills about the same number and no bit is left empty; a quantile of the distances would
/// move too, but one in a gap of them (the truck's, between its wheels and its body) jumps far
/// when the mark moves the surface a little.
const SHELLS: usize = 8 * PAYLOAD_BITS;

/// A shell's width, in units of the spread (the RMS deviation of the squared distance from its
/// mean over the surface): about 400 shells hold the surface within two spreads of the mean.
const SHELL_WIDTH: f64 = 1.0 / 100.0;

/// Quantizer levels the reader tries: step = `BASE · 2^(level/2)`, in units of the scale.
pub const LEVELS: std::ops::RangeInclusive<i32> = -14..=2;

/// Step of level 0, in units of the scale: level −9, the default strength's on a mesh of typical
/// proportions, is a step of 2.8e-4 of the scale.
const BASE: f64 = 6.4e-3;

/// Where a 1's lattice sits, in steps past a 0's: a third, not a half. With the two lattices
/// half a step apart, a shift of every distance by half a step (a simplifier that moves its
/// kept vertices inward, as the benchmark's does at 30 %) reads as the other payload with every
/// bit flipped and found beyond doubt (DamagedHelmet: 63 of 64 bits wrong, detected); a third
/// apart, no common turn of the phases lands each bit on one of its lattices.
const ONE_AT: f64 = 1.0 / 3.0;

/// A phase's distance `d` (in turns) to the nearer lattice, as a share of the phases at least
/// as near: on an unmarked mesh the phase is uniform, so this is uniform on [0, 1]. Within a
/// sixth of a turn both lattices count (so 4d); beyond it only the long arc between them does.
fn uniform_offset(d: f64) -> f64 {
    let near = ONE_AT / 2.0;
    if d <= near {
        4.0 * d
    } else {
        (4.0 * near + 2.0 * (d - near)).min(1.0)
    }
}

/// Most rounds of snapping the vertices in [`embed`]: each moves the centroid and the scale a
/// little, and the next snaps the vertices again in the frame the last one made, as long as
/// that brings them nearer their lattices.
const ROUNDS: usize = 4;

/// Points and weights of a quadrature over a triangle exact for polynomials of degree 4
/// (Dunavant's six-point rule): barycentric coordinates of one point of each orbit, the others
/// its rotations.
const QUADRATURE: [(f64, [f64; 3]); 2] = [
    (0.223_381_589_678_011, [0.108_103_018_168_070, 0.445_948_490_915_965, 0.445_948_490_915_965]),
    (0.109_951_743_655_322, [0.816_847_572_980_459, 0.091_576_213_509_771, 0.091_576_213_509_771]),
];

/// A surface's frame: its centroid, its scale and the spread of its squared distances.
type Frame = ([f64; 3], f64, f64);

/// A surface's own frame: its area centroid, its scale (RMS distance of the surface to the
/// centroid) and the spread of its squared distances to the centroid (in units of the scale
/// squared, their mean being 1), all exact integrals over the triangles.
fn frame(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Option<Frame> {
    let mut area = 0.0;
    let mut c = [0.0; 3];
    for t in triangles {
        let [a, b, d] = t.map(|i| positions[i as usize]);
        let w = 0.5 * norm(cross(sub(b, a), sub(d, a)));
        area += w;
        for k in 0..3 {
            c[k] += w * (a[k] + b[k] + d[k]) / 3.0;
        }
    }
    if !area.is_finite() || area <= 0.0 {
        return None;
    }
    c = c.map(|x| x / area);
    // ∫|q|² over a triangle is A/6 · (Σ|v_i|² + Σ_{i<j} v_i·v_j), the v_i relative to c.
    let mut second = 0.0;
    for t in triangles {
        let [a, b, d] = t.map(|i| sub(positions[i as usize], c));
        let w = 0.5 * norm(cross(sub(b, a), sub(d, a)));
        second += w / 6.0 * (dot(a, a) + dot(b, b) + dot(d, d) + dot(a, b) + dot(b, d) + dot(d, a));
    }
    let scale = (second / area).sqrt();
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let mut fourth = 0.0;
    for t in triangles {
        let v = t.map(|i| sub(positions[i as usize], c).map(|x| x / scale));
        let w = 0.5 * norm(cross(sub(v[1], v[0]), sub(v[2], v[0])));
        for (weight, b) in QUADRATURE {
            for k in 0..3 {
                let l = [b[k], b[(k + 1) % 3], b[(k + 2) % 3]];
                let q = [0, 1, 2].map(|a| l[0] * v[0][a] + l[1] * v[1][a] + l[2] * v[2][a]);
                let r2 = dot(q, q);
                fourth += w * weight * r2 * r2;
            }
        }
    }
    // The areas above are in units of the scale squared.
    let spread = (fourth * scale * scale / area - 1.0).max(0.0).sqrt();
    (spread > 0.0 && spread.is_finite()).then_some((c, scale, spread))
}

/// Where each vertex of a surface stands: its bit (by its shell) and its distance to the
/// centroid in units of the scale; `None` for a vertex no triangle uses.
fn stations(positions: &[[f64; 3]], triangles: &[[u32; 3]], bits: &[u32]) -> Option<Stations> {
    let own = frame(positions, triangles)?;
    Some(stations_in(positions, &used(positions.len(), triangles), bits, own))
}

/// Which of `count` vertices a triangle uses.
fn used(count: usize, triangles: &[[u32; 3]]) -> Vec<bool> {
    let mut used = vec![false; count];
    for t in triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    used
}

/// [`stations`] in a given frame (centroid, scale, spread), not the surface's own, of the
/// vertices `used` marks.
fn stations_in(positions: &[[f64; 3]], used: &[bool], bits: &[u32], frame: Frame) -> Stations {
    let (c, scale, spread) = frame;
    let at = positions
        .iter()
        .zip(used)
        .map(|(p, &u)| {
            let rho = norm(sub(*p, c)) / scale;
            u.then(|| (bit_at(rho, spread, bits), rho))
        })
        .collect();
    Stations { centroid: c, scale, at }
}

/// The bit a vertex at distance `rho` (in units of the scale) serves, by its shell of `rho²`
/// in a surface of `spread`, under the keyed shell order `bits`.
fn bit_at(rho: f64, spread: f64, bits: &[u32]) -> usize {
    let from_middle = ((rho * rho - 1.0) / (spread * SHELL_WIDTH)).floor() + (SHELLS / 2) as f64;
    let shell = from_middle.clamp(0.0, (SHELLS - 1) as f64) as usize;
    bits[shell] as usize % PAYLOAD_BITS
}

/// See [`stations`].
struct Stations {
    centroid: [f64; 3],
    scale: f64,
    at: Vec<Option<(usize, f64)>>,
}

/// Which bit each shell serves (its keyed rank modulo 64), and each bit's keyed dither (in
/// units of the step).
fn keyed(key: &Key) -> (Vec<u32>, Vec<f64>) {
    let bits = key.stream("radial/bits", 0).permutation(SHELLS);
    let mut s = key.stream("radial/dither", 0);
    (bits, (0..PAYLOAD_BITS).map(|_| s.unit()).collect())
}

/// The step of `level`, in units of the scale.
fn step(level: i32) -> f64 {
    BASE * 2f64.powf(level as f64 / 2.0)
}

/// The level for a robust mark of `strength` (RMS displacement in % of the bounding-box
/// diagonal) on a surface: the largest whose moves spend at most the radial layer's share of it.
/// Each vertex moves by a uniform share of ±step/2, so by step/√12 in RMS. Only the diagonal and
/// the scale enter, which a copy that kept its vertices shares; `None` for a surface without
/// area.
pub fn level_for_strength(strength: f64, positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Option<i32> {
    let (_, scale, _) = frame(positions, triangles)?;
    let mrms = RADIAL_SHARE.sqrt() * strength / 100.0 * crate::mesh::bbox_diagonal(positions) / scale;
    let delta = 12f64.sqrt() * mrms;
    if !delta.is_finite() || delta <= 0.0 {
        return Some(*LEVELS.start());
    }
    Some(((2.0 * (delta / BASE).log2()).floor() as i32).clamp(*LEVELS.start(), *LEVELS.end()))
}

/// Embeds `payload` into `positions` (welded order, with `triangles`; modified in place) at
/// quantizer `level`: each vertex moves along its direction from the centroid onto the nearest
/// distance of its bit's lattice. Moving the vertices moves the centroid and the scale a little,
/// so later rounds snap them again in the frame they made (`ROUNDS`).
pub fn embed(key: &Key, payload: u64, positions: &mut [[f64; 3]], triangles: &[[u32; 3]], level: i32) {
    let (bits, dither) = keyed(key);
    let delta = step(level);
    let lattice = |b: usize| dither[b] + if bit(payload, b) { ONE_AT } else { 0.0 };
    // The mean distance of the vertices to their lattices, in steps, in the frame they make.
    let miss = |now: &Stations| {
        let n = now.at.iter().flatten().count().max(1) as f64;
        now.at
            .iter()
            .flatten()
            .map(|&(b, rho)| ((rho / delta - lattice(b)) - (rho / delta - lattice(b)).round()).abs())
            .sum::<f64>()
            / n
    };
    let mut best: Option<(f64, Vec<[f64; 3]>)> = None;
    for round in 0..=ROUNDS {
        let Some(now) = stations(positions, triangles, &bits) else {
            return;
        };
        if round > 0 {
            // On a mesh of a few large triangles (the truck's panels) a snap moves the frame by
            // more than the last one did, and the rounds drift apart: keep the best.
            let m = miss(&now);
            if best.as_ref().is_some_and(|(b, _)| m >= *b) {
                break;
            }
            best = Some((m, positions.to_vec()));
            if round == ROUNDS {
                break;
            }
        }
        for (p, at) in positions.iter_mut().zip(&now.at) {
            let Some((b, rho)) = *at else {
                continue;
            };
            let target = ((rho / delta - lattice(b)).round() + lattice(b)) * delta;
            let r = sub(*p, now.centroid);
            let d = norm(r);
            if !d.is_finite() || d <= 0.0 {
                continue;
            }
            let s = target * now.scale / d;
            *p = [0, 1, 2].map(|k| now.centroid[k] + r[k] * s);
        }
    }
    if let Some((_, kept)) = best {
        positions.copy_from_slice(&kept);
    }
}

/// A reading of the radial layer.
#[derive(Debug, Clone)]
pub struct RadialRead {
    /// The payload read.
    pub payload: u64,
    /// Each bit's phase's distance to its nearer lattice as a uniform offset (0 on it, 1 as far
    /// as a phase can be).
    pub offsets: Vec<f64>,
    /// The level read.
    pub level: i32,
    /// The share of the prior this reading was taken at.
    pub prior_weight: f64,
    /// `ln` of the bound on the chance of offsets this small, paid for the choice.
    pub ln_p: f64,
    /// The bits (payload order, most significant first) whose shells hold no vertex of the
    /// surface: their bit in `payload` is a 0 read from nothing, their offset 1. A bit's eight
    /// keyed shells can all fall where the surface has none (Spot, under about one key in 700).
    pub empty: u64,
}

/// Reads the lattices of a suspect's surface (`positions` welded, with `triangles`) under `key`
/// at every quantizer level; `weight` is this reading's share of the prior, which the levels
/// share as half on the default strength's level (on the suspect) and the rest evenly. Each bit
/// reads as the phase of its vertices' distances on its lattice, averaged on the circle: with a
/// uniformly random dither that phase is uniform, and its distance to the nearer lattice is
/// turned into a uniform offset. Returns the best reading, its bound corrected for the choice,
/// or `None` for a surface without area.
pub fn read(key: &Key, positions: &[[f64; 3]], triangles: &[[u32; 3]], weight: f64) -> Option<RadialRead> {
    let default_level = level_for_strength(DEFAULT_STRENGTH, positions, triangles)?;
    let (bits, dither) = keyed(key);
    let now = stations(positions, triangles, &bits)?;
    let others = (LEVELS.clone().count() - 1) as f64;
    let mut best: Option<RadialRead> = None;
    for level in LEVELS {
        let prior_weight = weight * if level == default_level { 0.5 } else { 0.5 / others };
        let r = read_level(&now, &dither, level, prior_weight);
        if best.as_ref().is_none_or(|b| r.ln_p < b.ln_p) {
            best = Some(r);
        }
    }
    best
}

/// The reading of `now` at one quantizer `level`, its bound paid for `prior_weight`.
fn read_level(now: &Stations, dither: &[f64], level: i32, prior_weight: f64) -> RadialRead {
    let tau = std::f64::consts::TAU;
    let delta = step(level);
    let mut sums = vec![(0.0f64, 0.0f64); PAYLOAD_BITS];
    for &(b, rho) in now.at.iter().flatten() {
        let phase = tau * ((rho / delta - dither[b]).rem_euclid(1.0));
        sums[b].0 += phase.cos();
        sums[b].1 += phase.sin();
    }
    let mut payload = 0u64;
    let mut empty = 0u64;
    let mut offsets = vec![1.0; PAYLOAD_BITS];
    for (b, &(x, y)) in sums.iter().enumerate() {
        if x == 0.0 && y == 0.0 {
            empty |= 1u64 << (63 - b);
            continue;
        }
        // The phase in turns, its distance to the lattice of a 0 (at 0) and of a 1.
        let phi = (y.atan2(x) / tau).rem_euclid(1.0);
        let around = |at: f64| {
            let d = (phi - at).rem_euclid(1.0);
            d.min(1.0 - d)
        };
        let (d0, d1) = (around(0.0), around(ONE_AT));
        if d1 < d0 {
            payload |= 1u64 << (63 - b);
        }
        offsets[b] = uniform_offset(d0.min(d1));
    }
    let ln_p = (uniform_offsets_ln_p(&offsets) - prior_weight.ln()).min(0.0);
    RadialRead { payload, offsets, level, prior_weight, ln_p, empty }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An octahedron subdivided `n` times at its midpoints and pushed out onto a lopsided blob.
    pub(super) fn blob(n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let mut p = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let mut t: Vec<[u32; 3]> =
            vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
        for _ in 0..n {
            let mut mid = std::collections::BTreeMap::new();
            let mut next = Vec::new();
            for tri in &t {
                let m: Vec<u32> = (0..3)
                    .map(|k| {
                        let (a, b) = (tri[k].min(tri[(k + 1) % 3]), tri[k].max(tri[(k + 1) % 3]));
                        *mid.entry((a, b)).or_insert_with(|| {
                            let (x, y) = (p[a as usize], p[b as usize]);
                            p.push([(x[0] + y[0]) / 2.0, (x[1] + y[1]) / 2.0, (x[2] + y[2]) / 2.0]);
                            (p.len() - 1) as u32
                        })
                    })
                    .collect();
                next.extend([[tri[0], m[0], m[2]], [m[0], tri[1], m[1]], [m[2], m[1], tri[2]], [m[0], m[1], m[2]]]);
            }
            t = next;
        }
        for q in &mut p {
            let l = norm(*q);
            let u = q.map(|x| x / l);
            let r = 1.0 + 0.3 * u[2] + 0.15 * u[0] * u[0] + 0.1 * (3.0 * u[0]).sin() * u[1];
            *q = [1.6 * u[0] * r, u[1] * r, 0.8 * u[2] * r];
        }
        (p, t)
    }

    type Positions = Vec<[f64; 3]>;

    /// The blob unmarked, marked with `payload` at `level` under the key `shells`, its triangles
    /// and the key.
    fn marked_blob(payload: u64, level: i32) -> (Positions, Positions, Vec<[u32; 3]>, Key) {
        let (p, t) = blob(5);
        let key = Key::from_passphrase("shells");
        let mut marked = p.clone();
        embed(&key, payload, &mut marked, &t, level);
        (p, marked, t, key)
    }

    #[test]
    fn a_marked_surface_reads_back_and_an_unmarked_one_does_not() {
        let payload = 0x0123_4567_89ab_cdef;
        let (p, marked, t, key) = marked_blob(payload, -6);
        let r = read(&key, &marked, &t, 1.0).unwrap();
        assert_eq!(r.payload, payload);
        assert_eq!(r.level, -6, "the level it was marked at");
        assert!(r.ln_p < -30.0, "{r:?}");
        let r = read(&key, &p, &t, 1.0).unwrap();
        assert!(r.ln_p > -10.0, "{r:?}");
    }

    #[test]
    fn a_renumbered_turned_and_scaled_copy_reads_alike() {
        let payload = 0xfedc_ba98_7654_3210;
        let (_, marked, t, key) = marked_blob(payload, -4);
        // Vertices in reverse order, turned a quarter about z, doubled and moved.
        let n = marked.len() as u32;
        let q: Vec<[f64; 3]> = marked.iter().rev().map(|v| [-2.0 * v[1] + 5.0, 2.0 * v[0] - 1.0, 2.0 * v[2]]).collect();
        let tq: Vec<[u32; 3]> = t.iter().map(|tri| tri.map(|i| n - 1 - i)).collect();
        let r = read(&key, &q, &tq, 1.0).unwrap();
        assert_eq!(r.payload, payload);
        assert!(r.ln_p < -30.0, "{r:?}");
    }
}

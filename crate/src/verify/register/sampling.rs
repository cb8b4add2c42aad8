//! Points to register with, taken so that no numbering matters: a mesh's distinct positions in
//! the order of a hash of their coordinates, and points spread uniformly by area over a surface
//! (hashed for a suspect, so any prefix is a uniform subset; low-discrepancy for the original).

use crate::numeric::minmax;
use crate::numeric::vec3::{cross, dot, sub};

/// True for a positive number (false for zero, negatives and NaN).
pub(super) fn positive(x: f64) -> bool {
    x > 0.0
}

pub(super) fn bbox_center(points: &[[f64; 3]]) -> [f64; 3] {
    let (lo, hi) = minmax::bounds(points);
    [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])]
}

/// SplitMix64 finaliser: a fixed hash, used to sample points independently of their order.
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

fn position_hash(p: [f64; 3]) -> u64 {
    let b = p.map(|c| (c + 0.0).to_bits());
    mix(b[0] ^ mix(b[1] ^ mix(b[2] ^ 0x5EED)))
}

/// Distinct positions ordered by a hash of their coordinates: any prefix is a well-spread sample,
/// and the order (so the registration) does not depend on how the suspect numbers its vertices.
pub(super) fn sample_order(points: &[[f64; 3]]) -> Vec<[f64; 3]> {
    let mut keyed: Vec<(u64, [f64; 3])> = points.iter().map(|&p| (position_hash(p), p)).collect();
    keyed.sort_by(|a, b| {
        a.0.cmp(&b.0).then(a.1[0].total_cmp(&b.1[0])).then(a.1[1].total_cmp(&b.1[1])).then(a.1[2].total_cmp(&b.1[2]))
    });
    keyed.dedup_by(|a, b| a.1 == b.1);
    keyed.into_iter().map(|(_, p)| p).collect()
}

/// Whether `points` holds at least 3 distinct positions (the count [`sample_order`] keeps).
pub(super) fn three_distinct(points: &[[f64; 3]]) -> bool {
    let Some(&a) = points.first() else { return false };
    let Some(&b) = points.iter().find(|&&p| p != a) else { return false };
    points.iter().any(|&p| p != a && p != b)
}

/// About `count` points spread uniformly by area over a triangle surface, in an order given by
/// hashes: every triangle's share of samples and their places come from a hash of its corner
/// positions, so neither vertex nor face numbering (nor the corner order within a face) changes
/// the sample set, and any prefix of the result is a uniform random subset.
///
/// Sampling the surface rather than the vertices keeps the fit unbiased for remeshed suspects:
/// a simplifier places vertices outside convex regions, so vertex samples would shrink the
/// estimated scale.
pub(super) fn hashed_surface_samples(points: &[[f64; 3]], triangles: &[[u32; 3]], count: usize) -> Vec<[f64; 3]> {
    let area = |t: &[u32; 3]| {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let n = cross(sub(b, a), sub(c, a));
        0.5 * dot(n, n).sqrt()
    };
    let total: f64 = triangles.iter().map(area).sum();
    if !positive(total) {
        return Vec::new();
    }
    let unit = |h: u64| (h >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    // Each vertex hashed once rather than once per corner (about six corners per vertex).
    let hashes: Vec<u64> = points.iter().map(|&p| position_hash(p)).collect();
    let mut out: Vec<(u64, [f64; 3])> = Vec::with_capacity(count + count / 8);
    for t in triangles {
        let mut corners = t.map(|i| (hashes[i as usize], points[i as usize]));
        corners.sort_by(|a, b| {
            a.0.cmp(&b.0)
                .then(a.1[0].total_cmp(&b.1[0]))
                .then(a.1[1].total_cmp(&b.1[1]))
                .then(a.1[2].total_cmp(&b.1[2]))
        });
        let h = mix(corners[0].0 ^ mix(corners[1].0 ^ mix(corners[2].0)));
        let expected = area(t) / total * count as f64;
        let n = (expected + unit(h)).floor() as u64;
        let (a, b, c) = (corners[0].1, corners[1].1, corners[2].1);
        let (ab, ac) = (sub(b, a), sub(c, a));
        for j in 0..n {
            let k = mix(h ^ (j + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let mut r1 = unit(mix(k ^ 1));
            let mut r2 = unit(mix(k ^ 2));
            if r1 + r2 > 1.0 {
                r1 = 1.0 - r1;
                r2 = 1.0 - r2;
            }
            out.push((
                k,
                [a[0] + r1 * ab[0] + r2 * ac[0], a[1] + r1 * ab[1] + r2 * ac[1], a[2] + r1 * ab[2] + r2 * ac[2]],
            ));
        }
    }
    out.sort_by(|a, b| {
        a.0.cmp(&b.0).then(a.1[0].total_cmp(&b.1[0])).then(a.1[1].total_cmp(&b.1[1])).then(a.1[2].total_cmp(&b.1[2]))
    });
    out.into_iter().map(|(_, p)| p).collect()
}

/// `count` points spread uniformly by area over the surface (stratified along the cumulative
/// area, barycentric coordinates from the R2 low-discrepancy sequence): deterministic. Each
/// comes with the index of the triangle it lies on.
pub(super) fn surface_samples(points: &[[f64; 3]], triangles: &[[u32; 3]], count: usize) -> (Vec<[f64; 3]>, Vec<u32>) {
    let mut cum = Vec::with_capacity(triangles.len());
    let mut total = 0.0;
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        total += 0.5 * dot(cross(sub(b, a), sub(c, a)), cross(sub(b, a), sub(c, a))).sqrt();
        cum.push(total);
    }
    if !positive(total) {
        return triangles.iter().enumerate().map(|(f, t)| (points[t[0] as usize], f as u32)).unzip();
    }
    const A1: f64 = 0.754_877_666_246_692_7;
    const A2: f64 = 0.569_840_290_998_053_2;
    (0..count)
        .map(|k| {
            let u = (k as f64 + 0.5) / count as f64 * total;
            let f = cum.partition_point(|&c| c < u).min(triangles.len() - 1);
            let [a, b, c] = triangles[f].map(|i| points[i as usize]);
            let mut r1 = (0.5 + k as f64 * A1).fract();
            let mut r2 = (0.5 + k as f64 * A2).fract();
            if r1 + r2 > 1.0 {
                r1 = 1.0 - r1;
                r2 = 1.0 - r2;
            }
            let (ab, ac) = (sub(b, a), sub(c, a));
            ([a[0] + r1 * ab[0] + r2 * ac[0], a[1] + r1 * ab[1] + r2 * ac[1], a[2] + r1 * ab[2] + r2 * ac[2]], f as u32)
        })
        .unzip()
}

//! Morton (Z-curve) order of points: queries made in it find the nodes they share still in cache,
//! and the BVH's leaves are runs of it.

use crate::numeric::minmax;

/// Indices of `points` in Morton (Z-curve) order of their cells on a 1024³ grid over their
/// bounding box, ties by index: consecutive points are near each other, so queries made in this
/// order find the nodes they share still in cache.
pub fn spatial_order(points: &[[f64; 3]]) -> Vec<u32> {
    morton_sorted(points).into_iter().map(|(_, i)| i).collect()
}

/// `(Morton code, index)` of `points` on a 1024³ grid over their bounding box, sorted (so ties
/// go by index); see [`spatial_order`].
pub(super) fn morton_sorted(points: &[[f64; 3]]) -> Vec<(u64, u32)> {
    let (lo, hi) = minmax::bounds(points);
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let k = [0, 1, 2].map(|a| if ext[a] > 0.0 { 1023.0 / ext[a] } else { 0.0 });
    // Spreads the low 10 bits of `v` to every third bit.
    let spread = |v: u64| {
        let mut x = v & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut keyed: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // NaN and out-of-range values saturate in `as`, so any input gives some cell.
            let c = [0, 1, 2].map(|a| ((p[a] - lo[a]) * k[a]) as u64);
            (spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed
}

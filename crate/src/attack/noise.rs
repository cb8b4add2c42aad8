//! Noise attack: every coordinate of every (welded) vertex moves by a uniform random amount in
//! [−A·d̄, A·d̄], d̄ the mean distance of the vertices to their centroid, A given in percent.

use super::unweld;
use crate::error::Result;
use crate::mesh::{centroid, RawMesh, WeldedMesh};
use crate::numeric::random::Stream;
use crate::numeric::vec3::{norm, sub};

/// Adds uniform noise of amplitude `percent` % of d̄ (seeded). Noise is drawn per welded vertex in
/// canonical order, so seam duplicates move together and the file's vertex order does not matter.
pub fn noise(mesh: &RawMesh, percent: f64, seed: u64) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let a = percent / 100.0 * mean_centroid_distance(&w.positions);
    let mut rng = Stream::from_u64(seed);
    let moved: Vec<[f64; 3]> = w
        .positions
        .iter()
        .map(|p| [p[0] + rng.uniform(-a, a), p[1] + rng.uniform(-a, a), p[2] + rng.uniform(-a, a)])
        .collect();
    Ok(unweld(mesh, &w, &moved))
}

/// d̄, the benchmark's unit of noise: the mean distance of `points` to their centroid.
pub fn mean_centroid_distance(points: &[[f64; 3]]) -> f64 {
    let c = centroid(points);
    points.iter().map(|&p| norm(sub(p, c))).sum::<f64>() / points.len() as f64
}

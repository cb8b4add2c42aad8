//! Noise attack: every coordinate of every (welded) vertex moves by a uniform random amount in
//! [−A·d̄, A·d̄], d̄ the mean distance of the vertices to their centroid, A given in percent.

use super::{unweld, AttackRng};
use crate::error::Result;
use crate::mesh::{norm, sub, RawMesh, WeldedMesh};

/// Adds uniform noise of amplitude `percent` % of d̄ (seeded). Noise is drawn per welded vertex in
/// canonical order, so seam duplicates move together and the file's vertex order does not matter.
pub fn noise(mesh: &RawMesh, percent: f64, seed: u64) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let n = w.positions.len() as f64;
    let mut c = [0.0; 3];
    for p in &w.positions {
        for k in 0..3 {
            c[k] += p[k] / n;
        }
    }
    let dbar = w.positions.iter().map(|&p| norm(sub(p, c))).sum::<f64>() / n;
    let a = percent / 100.0 * dbar;
    let mut rng = AttackRng::new(seed);
    let moved: Vec<[f64; 3]> = w
        .positions
        .iter()
        .map(|p| [p[0] + rng.uniform(-a, a), p[1] + rng.uniform(-a, a), p[2] + rng.uniform(-a, a)])
        .collect();
    Ok(unweld(mesh, &w, &moved))
}

//! Cropping attack: a plane of random orientation cuts away a share of the vertices; faces
//! touching a removed vertex go too, and vertices left without a face are dropped.

use crate::error::{MeshmarkError, Result};
use crate::mesh::{RawMesh, WeldedMesh};
use crate::numeric::random::Stream;
use crate::numeric::vec3::dot;

/// Removes the `percent` % of welded vertices farthest along a random direction (seeded), so
/// the cut is a plane; the rest is compacted in welded order.
pub fn crop(mesh: &RawMesh, percent: f64, seed: u64) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let dir = Stream::from_u64(seed).unit_vector();
    crop_along(&w.positions, &w.triangles, dir, percent)
}

/// Removes the `percent` % of vertices with the largest projection on `dir` (ties by index).
pub fn crop_along(positions: &[[f64; 3]], triangles: &[[u32; 3]], dir: [f64; 3], percent: f64) -> Result<RawMesh> {
    let n = positions.len();
    let cut = ((percent / 100.0) * n as f64).round() as usize;
    let mut order: Vec<u32> = (0..n as u32).collect();
    order.sort_by(|&a, &b| dot(positions[b as usize], dir).total_cmp(&dot(positions[a as usize], dir)).then(a.cmp(&b)));
    let mut removed = vec![false; n];
    for &i in &order[..cut.min(n)] {
        removed[i as usize] = true;
    }
    let kept: Vec<[u32; 3]> = triangles.iter().copied().filter(|t| t.iter().all(|&i| !removed[i as usize])).collect();
    if kept.is_empty() {
        return Err(MeshmarkError::NoFaces);
    }
    Ok(RawMesh::compact(positions, &kept))
}

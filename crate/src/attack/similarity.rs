//! Similarity attack: a random rotation (uniform over SO(3)), uniform scale in [0.5, 2) and
//! translation of up to one bounding-box diagonal per axis, applied to every vertex.

use crate::mesh::{bbox_diagonal, RawMesh};
use crate::numeric::random::Stream;
use crate::numeric::similarity::Similarity;

/// Draws the random similarity the attack applies to a mesh of bounding-box diagonal `diag`.
pub fn random_similarity(seed: u64, diag: f64) -> Similarity {
    let mut rng = Stream::from_u64(seed);
    let rotation = rng.rotation();
    let scale = rng.uniform(0.5, 2.0);
    let translation = [rng.uniform(-diag, diag), rng.uniform(-diag, diag), rng.uniform(-diag, diag)];
    Similarity { rotation, scale, translation }
}

/// Applies a random similarity (seeded) to all vertices; returns the mesh and the transform
/// (which maps input positions to output positions).
pub fn similarity(mesh: &RawMesh, seed: u64) -> (RawMesh, Similarity) {
    let s = random_similarity(seed, bbox_diagonal(&mesh.positions).max(f64::MIN_POSITIVE));
    let out =
        RawMesh { positions: mesh.positions.iter().map(|&p| s.apply(p)).collect(), triangles: mesh.triangles.clone() };
    (out, s)
}

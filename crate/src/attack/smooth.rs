//! Smoothing attack: Laplacian (umbrella) smoothing v ← v + λ(mean of neighbours − v) with
//! λ = 0.03, all vertices updated together each iteration, boundary vertices held fixed.

use super::unweld;
use crate::error::Result;
use crate::mesh::laplacian::smooth_step;
use crate::mesh::{EdgeTopology, RawMesh, WeldedMesh};

/// The benchmark's smoothing step size.
pub const LAMBDA: f64 = 0.03;

/// Runs `iterations` umbrella steps on the welded mesh. Vertices on an edge with other than two
/// faces (boundary or non-manifold) are held fixed, as the benchmark prescribes.
pub fn smooth(mesh: &RawMesh, iterations: u64) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let adj = w.adjacency();
    let fixed = EdgeTopology::new(&w.triangles).boundary_vertices(w.positions.len());
    let mut cur = w.positions.clone();
    let mut next = cur.clone();
    for _ in 0..iterations {
        smooth_step(&adj, &fixed, LAMBDA, &cur, &mut next);
        std::mem::swap(&mut cur, &mut next);
    }
    Ok(unweld(mesh, &w, &cur))
}

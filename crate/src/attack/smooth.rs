//! Smoothing attack: Laplacian (umbrella) smoothing v ← v + λ(mean of neighbours − v) with
//! λ = 0.03, all vertices updated together each iteration, boundary vertices held fixed.

use super::{unweld, EdgeTopology};
use crate::error::Result;
use crate::mesh::{RawMesh, WeldedMesh};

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
        for i in 0..cur.len() {
            let row = adj.row(i);
            if fixed[i] || row.is_empty() {
                next[i] = cur[i];
                continue;
            }
            let mut m = [0.0; 3];
            for &j in row {
                for k in 0..3 {
                    m[k] += cur[j as usize][k];
                }
            }
            let inv = 1.0 / row.len() as f64;
            for k in 0..3 {
                next[i][k] = cur[i][k] + LAMBDA * (m[k] * inv - cur[i][k]);
            }
        }
        std::mem::swap(&mut cur, &mut next);
    }
    Ok(unweld(mesh, &w, &cur))
}

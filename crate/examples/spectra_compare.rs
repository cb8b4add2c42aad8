//! Compares the robust scheme's partial spectra (shift-invert Lanczos) with the full dense
//! decomposition on every patch of a mesh: time of each and the largest eigenvalue and eigenvector
//! differences. `cargo run --release --example spectra_compare -- mesh.obj`.

use meshmark::mesh::WeldedMesh;
use meshmark::partition::partition;
use meshmark::spectral::PatchBasis;
use std::time::Instant;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let doc = meshmark::formats::read(&path, &bytes).unwrap();
    let m = WeldedMesh::weld(doc.mesh()).unwrap();
    let adj = m.adjacency();
    let t = Instant::now();
    let p = partition(&adj, 500);
    println!("partition {:.3}s, {} patches", t.elapsed().as_secs_f64(), p.patches.len());
    let (mut td, mut ts, mut maxerr, mut maxvec) = (0.0, 0.0, 0.0f64, 0.0f64);
    for patch in &p.patches {
        let h = meshmark::robust::harmonics_needed(patch.len(), p.patches.len());
        let t = Instant::now();
        let mut d = PatchBasis::compute(patch, &adj).unwrap();
        d.truncate(h);
        td += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let s = PatchBasis::compute_low(patch, &adj, h).unwrap();
        ts += t.elapsed().as_secs_f64();
        for k in 0..h {
            maxerr = maxerr.max((d.eigenvalues[k] - s.eigenvalues[k]).abs());
            let dot: f64 = (0..patch.len()).map(|i| d.w[(i, k)] * s.w[(i, k)]).sum();
            maxvec = maxvec.max(1.0 - dot.abs());
        }
    }
    println!("dense {td:.3}s lanczos {ts:.3}s max eigenvalue diff {maxerr:e} max 1-|dot| {maxvec:e}");
}

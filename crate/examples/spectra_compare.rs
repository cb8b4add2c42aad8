//! Compares the robust scheme's partial spectra (shift-invert Lanczos) with the full dense
//! decomposition on every patch of a mesh: time of each and the largest eigenvalue and eigenvector
//! differences. `cargo run --release --example spectra_compare -- mesh.obj [--runs N] [--no-dense]`; with
//! `--runs N` the Lanczos pass is repeated N times and its median printed (the dense one once).

use meshmark::mesh::partition::partition;
use meshmark::mesh::WeldedMesh;
use meshmark::spectral::PatchBasis;
use std::time::Instant;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let runs: usize =
        args.iter().position(|a| a == "--runs").and_then(|i| args.get(i + 1)).and_then(|r| r.parse().ok()).unwrap_or(1);
    let bytes = std::fs::read(path).unwrap();
    let doc = meshmark::io::read(path, &bytes).unwrap();
    let m = WeldedMesh::weld(doc.mesh()).unwrap();
    let adj = m.adjacency();
    let t = Instant::now();
    let p = partition(&adj, 500);
    println!("partition {:.3}s, {} patches", t.elapsed().as_secs_f64(), p.patches.len());
    let mut times = Vec::new();
    let mut sparse = Vec::new();
    for _ in 0..runs {
        let t = Instant::now();
        sparse = p
            .patches
            .iter()
            .map(|patch| {
                PatchBasis::compute_low(
                    patch,
                    &adj,
                    meshmark::schemes::robust::params::harmonics_needed(patch.len(), p.patches.len()),
                )
                .unwrap()
            })
            .collect::<Vec<_>>();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let ts = times[times.len() / 2];
    let (mut td, mut maxerr, mut maxvec, mut maxorth) = (0.0, 0.0f64, 0.0f64, 0.0f64);
    if args.iter().any(|a| a == "--no-dense") {
        println!("lanczos {ts:.4}s (median of {runs})");
        return;
    }
    for (patch, s) in p.patches.iter().zip(&sparse) {
        let h = s.harmonics();
        let t = Instant::now();
        let mut d = PatchBasis::compute(patch, &adj).unwrap();
        d.truncate(h);
        td += t.elapsed().as_secs_f64();
        for k in 0..h {
            maxerr = maxerr.max((d.eigenvalues[k] - s.eigenvalues[k]).abs());
            let dot: f64 = (0..patch.len()).map(|i| d.w[(i, k)] * s.w[(i, k)]).sum();
            maxvec = maxvec.max(1.0 - dot.abs());
            for l in 0..k {
                let o: f64 = (0..patch.len()).map(|i| s.w[(i, k)] * s.w[(i, l)]).sum();
                maxorth = maxorth.max(o.abs());
            }
        }
    }
    println!(
        "dense {td:.3}s lanczos {ts:.4}s (median of {runs}) max eigenvalue diff {maxerr:e} max 1-|dot| {maxvec:e} max |orthogonality| {maxorth:e}"
    );
}

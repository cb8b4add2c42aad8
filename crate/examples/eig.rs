use std::time::Instant;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let (_d, w) = meshmark::pipeline::load(&path, &bytes).unwrap();
    let adj = w.adjacency();
    let p = meshmark::partition::partition(&adj, 500);
    let patch = &p.patches[3];
    let t = Instant::now();
    let full = meshmark::spectral::PatchBasis::compute(patch, &adj).unwrap();
    println!("full {:.4}s n={}", t.elapsed().as_secs_f64(), patch.len());
    for count in [11, 21, 41] {
        let t = Instant::now();
        let low = meshmark::spectral::PatchBasis::compute_low(patch, &adj, count).unwrap();
        let mut maxerr: f64 = 0.0;
        for k in 0..count {
            let mut d = 0.0;
            for i in 0..patch.len() {
                d += low.w[(i, k)] * full.w[(i, k)];
            }
            maxerr = maxerr.max(1.0 - d.abs());
        }
        println!(
            "low {count}: {:.4}s eig err {:.2e} vec err {:.2e}",
            t.elapsed().as_secs_f64(),
            (low.eigenvalues[count - 1] - full.eigenvalues[count - 1]).abs(),
            maxerr
        );
    }
}

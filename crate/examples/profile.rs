use std::time::Instant;
fn main() {
    let path = std::env::args().nth(1).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let t = Instant::now();
    let (_doc, w) = meshmark::pipeline::load(&path, &bytes).unwrap();
    println!("load {:.3}", t.elapsed().as_secs_f64());
    let t = Instant::now();
    let adj = w.adjacency();
    let p = meshmark::partition::partition(&adj, 500);
    println!(
        "partition {:.3} patches {}",
        t.elapsed().as_secs_f64(),
        p.patches.len()
    );
    let t = Instant::now();
    let mut sizes = vec![];
    for patch in &p.patches {
        let _b = meshmark::spectral::PatchBasis::compute(patch, &adj).unwrap();
        sizes.push(patch.len());
    }
    println!(
        "bases {:.3} max size {:?}",
        t.elapsed().as_secs_f64(),
        sizes.iter().max()
    );
}

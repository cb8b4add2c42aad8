//! Prints, for each mesh given, a digest of its welded mesh (positions, triangles and the raw to
//! welded map) and the median weld time: run an old and a new build back to back to check that
//! a change to welding keeps its output identical (the vertex order decides the patches).
//!
//! `weld_check [--runs N] FILE...`
use meshmark::mesh::WeldedMesh;
use std::time::Instant;

fn fnv(h: u64, x: u64) -> u64 {
    x.to_le_bytes().iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

fn main() {
    let mut runs = 3usize;
    let mut args = std::env::args().skip(1);
    let mut files = Vec::new();
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|r| r.parse().ok()).unwrap_or(3),
            path => files.push(path.to_string()),
        }
    }
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let name = std::path::Path::new(&path).file_name().unwrap().to_string_lossy().to_string();
        let raw = meshmark::formats::read(&name, &bytes).unwrap().mesh().clone();
        let mut secs = Vec::new();
        let mut welded = None;
        for _ in 0..runs {
            let t = Instant::now();
            welded = Some(WeldedMesh::weld(&raw).unwrap());
            secs.push(t.elapsed().as_secs_f64());
        }
        let w = welded.unwrap();
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        for p in &w.positions {
            for c in p {
                h = fnv(h, c.to_bits());
            }
        }
        for t in &w.triangles {
            for &i in t {
                h = fnv(h, i as u64);
            }
        }
        for &r in &w.raw_to_welded {
            h = fnv(h, r as u64);
        }
        secs.sort_by(f64::total_cmp);
        println!(
            "{name} V {} T {} digest {h:016x} weld {:.4}s",
            w.positions.len(),
            w.triangles.len(),
            secs[secs.len() / 2]
        );
    }
}

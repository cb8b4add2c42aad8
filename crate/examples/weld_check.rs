//! Prints, for each mesh given, a digest of its welded mesh (positions, triangles and the raw to
//! welded map) and the median weld time: run an old and a new build back to back to check that
//! a change to welding keeps its output identical (the vertex order decides the patches).
//!
//! `weld_check [--runs N] FILE...`
mod common;
use common::{digest, median, read_mesh, runs_and_files, DIGEST_START};
use meshmark::mesh::WeldedMesh;
use std::time::Instant;

fn main() {
    let (runs, files) = runs_and_files(3);
    for path in files {
        let (name, raw) = read_mesh(&path);
        let mut secs = Vec::new();
        let mut welded = None;
        for _ in 0..runs {
            let t = Instant::now();
            welded = Some(WeldedMesh::weld(&raw).unwrap());
            secs.push(t.elapsed().as_secs_f64());
        }
        let w = welded.unwrap();
        let mut h = DIGEST_START;
        for p in &w.positions {
            for c in p {
                h = digest(h, &c.to_bits().to_le_bytes());
            }
        }
        for t in &w.triangles {
            for &i in t {
                h = digest(h, &(i as u64).to_le_bytes());
            }
        }
        for &r in &w.raw_to_welded {
            h = digest(h, &(r as u64).to_le_bytes());
        }
        println!("{name} V {} T {} digest {h:016x} weld {:.4}s", w.positions.len(), w.triangles.len(), median(secs));
    }
}

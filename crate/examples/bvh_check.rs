//! Prints, for each mesh given, the median time to build its `TriangleBvh` and to answer the
//! resampling queries (a line along every vertex normal, a closest point near every vertex),
//! with a digest of the answers: run an old and a new build back to back to check that a change
//! to the hierarchy keeps every answer identical and to compare their speed.
//!
//! `bvh_check [--runs N] FILE...`
mod common;
use common::{digest, median, read_mesh, runs_and_files, DIGEST_START};
use meshmark::mesh::spatial::TriangleBvh;
use meshmark::mesh::{vertex_normals, WeldedMesh};
use std::time::Instant;

fn main() {
    let (runs, files) = runs_and_files(5);
    for path in files {
        let (name, raw) = read_mesh(&path);
        let m = WeldedMesh::weld(&raw).unwrap();
        let normals = vertex_normals(&m.positions, &m.triangles);
        // A shifted copy, so the queries start off the surface as they do on a marked suspect.
        let diag = meshmark::mesh::bbox_diagonal(&m.positions);
        let shifted: Vec<[f64; 3]> =
            m.positions.iter().map(|p| [p[0] + 1e-4 * diag, p[1], p[2] - 2e-4 * diag]).collect();
        let (mut build, mut query) = (Vec::new(), Vec::new());
        let mut answers = 0;
        for _ in 0..runs {
            let t = Instant::now();
            let bvh = std::hint::black_box(TriangleBvh::new(&shifted, &m.triangles));
            build.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let mut h = DIGEST_START;
            for (p, n) in m.positions.iter().zip(&normals) {
                if let Some(hit) = bvh.line_nearest(*p, *n, 0.02 * diag) {
                    h = digest(digest(h, &(hit.triangle as u64).to_le_bytes()), &hit.t.to_bits().to_le_bytes());
                }
                if let Some(c) = bvh.closest_point_within(*p, (1e-3 * diag).powi(2)) {
                    h = digest(digest(h, &(c.triangle as u64).to_le_bytes()), &c.distance2.to_bits().to_le_bytes());
                }
            }
            query.push(t.elapsed().as_secs_f64());
            answers = h;
        }
        println!(
            "{name} T {} depth {} digest {answers:016x} build {:.4}s queries {:.4}s",
            m.triangles.len(),
            TriangleBvh::new(&shifted, &m.triangles).depth(),
            median(build),
            median(query)
        );
    }
}

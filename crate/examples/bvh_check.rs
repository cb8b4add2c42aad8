//! Prints, for each mesh given, the median time to build its `TriangleBvh` and to answer the
//! resampling queries (a line along every vertex normal, a closest point near every vertex),
//! with a digest of the answers: run an old and a new build back to back to check that a change
//! to the hierarchy keeps every answer identical and to compare their speed.
//!
//! `bvh_check [--runs N] FILE...`
use meshmark::mesh::{vertex_normals, WeldedMesh};
use meshmark::spatial::TriangleBvh;
use std::time::Instant;

fn fnv(h: u64, x: u64) -> u64 {
    x.to_le_bytes().iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let mut runs = 5usize;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|r| r.parse().ok()).unwrap_or(5),
            path => files.push(path.to_string()),
        }
    }
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let name = std::path::Path::new(&path).file_name().unwrap().to_string_lossy().to_string();
        let raw = meshmark::formats::read(&name, &bytes).unwrap().mesh().clone();
        let m = WeldedMesh::weld(&raw).unwrap();
        let normals = vertex_normals(&m.positions, &m.triangles);
        // A shifted copy, so the queries start off the surface as they do on a marked suspect.
        let diag = meshmark::mesh::bbox_diagonal(&m.positions);
        let shifted: Vec<[f64; 3]> =
            m.positions.iter().map(|p| [p[0] + 1e-4 * diag, p[1], p[2] - 2e-4 * diag]).collect();
        let (mut build, mut query) = (Vec::new(), Vec::new());
        let mut digest = 0;
        for _ in 0..runs {
            let t = Instant::now();
            let bvh = std::hint::black_box(TriangleBvh::new(&shifted, &m.triangles));
            build.push(t.elapsed().as_secs_f64());
            let t = Instant::now();
            let mut h = 0xcbf2_9ce4_8422_2325u64;
            for (p, n) in m.positions.iter().zip(&normals) {
                if let Some(hit) = bvh.line_nearest(*p, *n, 0.02 * diag) {
                    h = fnv(fnv(h, hit.triangle as u64), hit.t.to_bits());
                }
                if let Some(c) = bvh.closest_point_within(*p, (1e-3 * diag).powi(2)) {
                    h = fnv(fnv(h, c.triangle as u64), c.distance2.to_bits());
                }
            }
            query.push(t.elapsed().as_secs_f64());
            digest = h;
        }
        println!(
            "{name} T {} depth {} digest {digest:016x} build {:.4}s queries {:.4}s",
            m.triangles.len(),
            TriangleBvh::new(&shifted, &m.triangles).depth(),
            median(build),
            median(query)
        );
    }
}

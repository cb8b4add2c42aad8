//! Shared helpers of the geometry integration tests: load the fixture meshes, compare transforms.
#![allow(dead_code)]

use meshmark::mesh::{RawMesh, WeldedMesh};

/// Reads `tests/fixtures/meshes/<name>` (relative to the repository root).
pub fn load(name: &str) -> RawMesh {
    let path = format!("{}/../tests/fixtures/meshes/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    meshmark::io::read(name, &bytes).unwrap_or_else(|e| panic!("{path}: {e}")).mesh().clone()
}

/// Loads and welds a fixture.
pub fn welded(name: &str) -> WeldedMesh {
    WeldedMesh::weld(&load(name)).unwrap()
}

/// The welded mesh as a raw mesh.
pub fn as_raw(w: &WeldedMesh) -> RawMesh {
    RawMesh { positions: w.positions.clone(), triangles: w.triangles.clone() }
}

/// Deterministic pseudo-random numbers for test inputs (xorshift; tests need no crypto).
pub struct TestRng(pub u64);

impl TestRng {
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    pub fn point(&mut self, lo: f64, hi: f64) -> [f64; 3] {
        [lo + (hi - lo) * self.next(), lo + (hi - lo) * self.next(), lo + (hi - lo) * self.next()]
    }
}

/// CPU time of the calling thread in seconds (user + system, from /proc; 10 ms resolution; 0
/// where /proc is missing). The test machine is shared, so wall-clock time says little.
pub fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    let after = s.rsplit_once(')').map(|(_, r)| r).unwrap_or("");
    let f: Vec<&str> = after.split_whitespace().collect();
    let ticks: f64 =
        f.get(11).and_then(|v| v.parse().ok()).unwrap_or(0.0) + f.get(12).and_then(|v| v.parse().ok()).unwrap_or(0.0);
    ticks / 100.0
}

/// A simplification that keeps the positions of the vertices it keeps, as meshoptimizer's does:
/// `rounds` passes, each collapsing the flattest two thirds of a greedy independent set of
/// vertices (flattest first: the offset from the centroid of the neighbours, an edge collapse's
/// error in miniature) into their nearest neighbours, and dropping the faces that become
/// degenerate. Each pass removes about a sixth of the vertices.
pub fn collapse_onto_kept(raw: &RawMesh, rounds: usize) -> RawMesh {
    collapse(raw, rounds, false)
}

/// As [`collapse_onto_kept`], but every other collapse places the vertex it keeps at the middle
/// of the collapsed edge, as Blender's decimate does in about half its collapses: the rest of the
/// kept vertices stay where they were.
pub fn collapse_placing_half(raw: &RawMesh, rounds: usize) -> RawMesh {
    collapse(raw, rounds, true)
}

fn collapse(raw: &RawMesh, rounds: usize, place_half: bool) -> RawMesh {
    let mut mesh = as_raw(&WeldedMesh::weld(raw).unwrap());
    for _ in 0..rounds {
        let n = mesh.positions.len();
        let p = &mesh.positions;
        let mut nbrs = vec![Vec::new(); n];
        for t in &mesh.triangles {
            for k in 0..3 {
                let (a, b) = (t[k] as usize, t[(k + 1) % 3] as usize);
                if !nbrs[a].contains(&b) {
                    nbrs[a].push(b);
                    nbrs[b].push(a);
                }
            }
        }
        let d2 = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
        let offset = |i: usize| {
            let m = nbrs[i].len().max(1) as f64;
            let c: [f64; 3] = std::array::from_fn(|k| nbrs[i].iter().map(|&j| p[j][k]).sum::<f64>() / m);
            d2(c, p[i])
        };
        let mut order: Vec<(f64, usize)> = (0..n).filter(|&i| !nbrs[i].is_empty()).map(|i| (offset(i), i)).collect();
        order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut blocked = vec![false; n];
        let mut chosen = Vec::new();
        for &(_, i) in &order {
            if !blocked[i] {
                chosen.push(i);
                blocked[i] = true;
                for &j in &nbrs[i] {
                    blocked[j] = true;
                }
            }
        }
        chosen.truncate(chosen.len() * 2 / 3);
        let mut into = vec![u32::MAX; n];
        let mut placed = mesh.positions.clone();
        let mut moved_already = vec![false; n];
        for (k, i) in chosen.into_iter().enumerate() {
            let near =
                *nbrs[i].iter().min_by(|&&a, &&b| d2(p[i], p[a]).total_cmp(&d2(p[i], p[b])).then(a.cmp(&b))).unwrap();
            into[i] = near as u32;
            if place_half && k % 2 == 1 && !moved_already[near] {
                moved_already[near] = true;
                placed[near] = std::array::from_fn(|a| 0.5 * (p[i][a] + p[near][a]));
            }
        }
        let moved = |v: u32| if into[v as usize] == u32::MAX { v } else { into[v as usize] };
        let triangles: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .map(|t| t.map(moved))
            .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
            .collect();
        mesh = as_raw(&WeldedMesh::weld(&RawMesh { positions: placed, triangles }).unwrap());
    }
    mesh
}

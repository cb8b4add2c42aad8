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

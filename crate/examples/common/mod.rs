//! Helpers the check examples share: reading a mesh file, the FNV-1a digest their outputs are
//! compared by across builds, medians of timings, and the `[--runs N] FILE...` command line.
// Each example uses only some of these.
#![allow(dead_code)]

use meshmark::mesh::RawMesh;

/// The FNV-1a offset basis, the digest before any byte.
pub const DIGEST_START: u64 = 0xcbf2_9ce4_8422_2325;

/// Folds `bytes` into the FNV-1a digest `h`.
pub fn digest(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}

/// The middle value of `v` (the upper one of an even count).
pub fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// The mesh in the file at `path`, with the file's name.
pub fn read_mesh(path: &str) -> (String, RawMesh) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let name = std::path::Path::new(path).file_name().unwrap().to_string_lossy().to_string();
    let raw = meshmark::io::read(&name, &bytes).unwrap_or_else(|e| panic!("{path}: {e}")).mesh().clone();
    (name, raw)
}

/// `[--runs N] FILE...` from the command line: the runs (`default` without the option) and the
/// files.
pub fn runs_and_files(default: usize) -> (usize, Vec<String>) {
    let mut runs = default;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|r| r.parse().ok()).unwrap_or(default),
            path => files.push(path.to_string()),
        }
    }
    (runs, files)
}

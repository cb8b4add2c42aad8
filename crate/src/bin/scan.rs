//! Scan-sized benchmark meshes: every triangle of a mesh split into n² (edge points shared by
//! both faces), then the benchmark's noise at a small level so the surface has detail of its
//! own below the facets, written as binary little-endian PLY.
//!
//!   scan FILE --split N [--noise PERCENT] [--seed S] --out OUT.ply
//!
//! The bunny split 12 ways has 5.2 M vertices, 17 ways 10.4 M: the "5m" and "10m" meshes of
//! `npm run bench`. The output is written to a temporary name and renamed.

use meshmark::attack;
use meshmark::mesh::{RawMesh, WeldedMesh};
use std::collections::HashMap;
use std::io::Write;

fn split(mesh: &WeldedMesh, n: u32) -> RawMesh {
    let mut positions = mesh.positions.clone();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    let lerp = |a: [f64; 3], b: [f64; 3], t: f64| std::array::from_fn(|k| a[k] + (b[k] - a[k]) * t);
    // The k-th interior point of edge a→b (k in 1..n), made once per edge.
    let mut edge_point = |a: u32, b: u32, k: u32, positions: &mut Vec<[f64; 3]>| -> u32 {
        let (lo, hi, k) = if a < b { (a, b, k) } else { (b, a, n - k) };
        let first = *edges.entry((lo, hi)).or_insert_with(|| {
            let first = positions.len() as u32;
            for j in 1..n {
                positions.push(lerp(positions[lo as usize], positions[hi as usize], f64::from(j) / f64::from(n)));
            }
            first
        });
        first + k - 1
    };
    let mut triangles = Vec::with_capacity(mesh.triangles.len() * (n * n) as usize);
    let mut grid = vec![0u32; ((n + 1) * (n + 2) / 2) as usize];
    for &[a, b, c] in &mesh.triangles {
        let (pa, pb, pc) = (mesh.positions[a as usize], mesh.positions[b as usize], mesh.positions[c as usize]);
        // Row i (0..=n) from a towards b, column j (0..=n−i) towards c.
        let at = |i: u32, j: u32| (i * (2 * n + 3 - i) / 2 + j) as usize;
        for i in 0..=n {
            for j in 0..=n - i {
                let id = match (i, j) {
                    (0, 0) => a,
                    (i, 0) if i == n => b,
                    (0, j) if j == n => c,
                    (i, 0) => edge_point(a, b, i, &mut positions),
                    (0, j) => edge_point(a, c, j, &mut positions),
                    (i, j) if i + j == n => edge_point(b, c, j, &mut positions),
                    (i, j) => {
                        let (u, v) = (f64::from(i) / f64::from(n), f64::from(j) / f64::from(n));
                        positions.push(std::array::from_fn(|k| pa[k] + u * (pb[k] - pa[k]) + v * (pc[k] - pa[k])));
                        positions.len() as u32 - 1
                    }
                };
                grid[at(i, j)] = id;
            }
        }
        for i in 0..n {
            for j in 0..n - i {
                triangles.push([grid[at(i, j)], grid[at(i + 1, j)], grid[at(i, j + 1)]]);
                if i + j + 1 < n {
                    triangles.push([grid[at(i + 1, j)], grid[at(i + 1, j + 1)], grid[at(i, j + 1)]]);
                }
            }
        }
    }
    RawMesh { positions, triangles }
}

fn write_ply(path: &str, mesh: &RawMesh) -> std::io::Result<()> {
    let tmp = format!("{path}.part");
    {
        let mut out = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        write!(
            out,
            "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
            mesh.positions.len(),
            mesh.triangles.len()
        )?;
        for p in &mesh.positions {
            for x in p {
                out.write_all(&(*x as f32).to_le_bytes())?;
            }
        }
        for t in &mesh.triangles {
            out.write_all(&[3u8])?;
            for i in t {
                out.write_all(&(*i as i32).to_le_bytes())?;
            }
        }
        out.flush()?;
    }
    std::fs::rename(tmp, path)
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut file, mut n, mut noise, mut seed, mut out) = (None, 1u32, 0.02f64, 1u64, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--split" => n = args.next().and_then(|s| s.parse().ok()).unwrap_or(1),
            "--noise" => noise = args.next().and_then(|s| s.parse().ok()).unwrap_or(0.0),
            "--seed" => seed = args.next().and_then(|s| s.parse().ok()).unwrap_or(1),
            "--out" => out = args.next(),
            _ => file = Some(a),
        }
    }
    let (Some(file), Some(out)) = (file, out) else {
        eprintln!("usage: scan FILE --split N [--noise PERCENT] [--seed S] --out OUT.ply");
        std::process::exit(2);
    };
    let bytes = std::fs::read(&file).unwrap_or_else(|e| {
        eprintln!("{file}: {e}");
        std::process::exit(1)
    });
    let doc = meshmark::io::read(&file, &bytes).unwrap_or_else(|e| {
        eprintln!("{file}: {e}");
        std::process::exit(1)
    });
    let welded = WeldedMesh::weld(doc.mesh()).expect("a readable mesh welds");
    let mut mesh = split(&welded, n.max(1));
    if noise > 0.0 {
        mesh = attack::noise::noise(&mesh, noise, seed).expect("a split mesh welds");
    }
    if let Err(e) = write_ply(&out, &mesh) {
        eprintln!("{out}: {e}");
        std::process::exit(1);
    }
    println!("{out}: {} vertices, {} triangles", mesh.positions.len(), mesh.triangles.len());
}

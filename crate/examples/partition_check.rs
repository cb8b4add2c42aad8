//! Prints a digest of the partition (labels and patches) of each mesh given, and of a few
//! generated ones (regular grids, disjoint copies), with the median time of `partition` and of
//! `structural_rank`: run an old and a new build back to back to check that a change to
//! partition.rs keeps its output identical and to compare their speed.
//!
//! `partition_check [--runs N] [--targets 500,37] FILE...`
mod common;
use common::{digest, median, read_mesh, DIGEST_START};
use meshmark::mesh::partition::{partition, structural_rank};
use meshmark::mesh::{RawMesh, WeldedMesh};
use std::time::Instant;

/// `copies` disjoint translated copies of `m` in one mesh.
fn copies(m: &RawMesh, copies: usize, shift: f64) -> RawMesh {
    let mut out = RawMesh { positions: Vec::new(), triangles: Vec::new() };
    for c in 0..copies {
        let base = out.positions.len() as u32;
        out.positions.extend(m.positions.iter().map(|p| [p[0] + shift * c as f64, p[1], p[2]]));
        out.triangles.extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    out
}

fn main() {
    let mut runs = 1usize;
    let mut targets = vec![500usize];
    let mut meshes: Vec<(String, RawMesh)> = Vec::new();
    let mut args = std::env::args();
    args.next(); // the program itself
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|r| r.parse().ok()).unwrap_or(1),
            "--targets" => {
                targets = args.next().unwrap().split(',').map(|t| t.parse().unwrap()).collect();
            }
            "--generated" => {
                meshes.push(("grid60x40".into(), RawMesh::grid(60, 40)));
                meshes.push(("grid301x300".into(), RawMesh::grid(301, 300)));
                meshes.push(("grid2x200x100".into(), copies(&RawMesh::grid(200, 100), 2, 1000.0)));
                let mut mixed = RawMesh::grid(80, 30);
                let small = copies(&RawMesh::grid(7, 5), 3, 100.0);
                let base = mixed.positions.len() as u32;
                mixed.positions.extend(small.positions.iter().map(|p| [p[0], p[1] + 500.0, p[2]]));
                mixed.triangles.extend(small.triangles.iter().map(|t| t.map(|i| i + base)));
                meshes.push(("grid-mixed".into(), mixed));
            }
            path => {
                let (name, raw) = read_mesh(path);
                if name.starts_with("cow") {
                    meshes.push((format!("{name}x3"), copies(&raw, 3, 1000.0)));
                }
                meshes.push((name, raw));
            }
        }
    }
    for (name, raw) in &meshes {
        let welded = WeldedMesh::weld(raw).unwrap();
        let adj = welded.adjacency();
        let mut rank_secs = Vec::new();
        for _ in 0..runs {
            let t = Instant::now();
            std::hint::black_box(structural_rank(&adj));
            rank_secs.push(t.elapsed().as_secs_f64());
        }
        for &target in &targets {
            let mut secs = Vec::new();
            let mut p = None;
            for _ in 0..runs {
                let t = Instant::now();
                p = Some(partition(&adj, target));
                secs.push(t.elapsed().as_secs_f64());
            }
            let p = p.unwrap();
            let mut h = DIGEST_START;
            for &l in &p.labels {
                h = digest(h, &l.to_le_bytes());
            }
            for patch in &p.patches {
                h = digest(h, &u32::MAX.to_le_bytes());
                for &v in patch {
                    h = digest(h, &v.to_le_bytes());
                }
            }
            println!(
                "{name} V {} target {target} patches {} digest {h:016x} partition {:.4}s rank {:.4}s",
                adj.len(),
                p.patches.len(),
                median(secs),
                median(rank_secs.clone())
            );
        }
    }
}

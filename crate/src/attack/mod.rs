//! The attack suite of DESIGN.md §4 (Wang et al. 2010 benchmark, plus cropping): one entry point,
//! [`apply`], by name and level, every attack deterministic given a seed. This file owns the
//! dispatcher, the standard levels, the seeded random source and the edge topology the attacks share.
//!
//! Attacks that only move vertices (`similarity`, `noise`, `smooth`, `quantize`) return the input's
//! vertex list in the input's order and its faces unchanged, so a caller can write the result back
//! into the original file. The others return a new (welded) mesh.

use crate::error::{MeshmarkError, Result};
use crate::mesh::{RawMesh, WeldedMesh};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

pub mod crop;
pub mod file;
pub mod noise;
pub mod quantize;
pub mod reorder;
pub mod similarity;
pub mod simplify;
pub mod smooth;
pub mod subdivide;

/// One attack of the suite and the levels the benchmark runs it at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttackSpec {
    /// Name accepted by [`apply`].
    pub name: &'static str,
    /// Standard levels (a single `0.0` for attacks without a level).
    pub levels: &'static [f64],
    /// What the level means, for reports.
    pub unit: &'static str,
}

/// Every attack with its standard levels (DESIGN.md §4), in benchmark order.
pub const STANDARD: &[AttackSpec] = &[
    AttackSpec { name: "reorder", levels: &[0.0], unit: "" },
    AttackSpec { name: "similarity", levels: &[0.0], unit: "" },
    AttackSpec { name: "noise", levels: &[0.05, 0.10, 0.30, 0.50], unit: "% of mean centroid distance" },
    AttackSpec { name: "smooth", levels: &[5.0, 10.0, 30.0, 50.0], unit: "iterations" },
    AttackSpec { name: "quantize", levels: &[11.0, 10.0, 9.0, 8.0, 7.0], unit: "bits" },
    AttackSpec { name: "subdivide-midpoint", levels: &[0.0], unit: "" },
    AttackSpec { name: "subdivide-loop", levels: &[0.0], unit: "" },
    AttackSpec { name: "simplify", levels: &[10.0, 30.0, 50.0, 70.0, 90.0], unit: "% of faces removed" },
    AttackSpec { name: "crop", levels: &[10.0, 30.0, 50.0], unit: "% of vertices removed" },
    AttackSpec { name: "combined", levels: &[0.0], unit: "" },
];

/// Does the attack only move vertices (keeping the vertex list, its order and the faces), so its
/// result can be written back into the attacked file in place?
pub fn moves_vertices_only(name: &str) -> bool {
    matches!(name, "similarity" | "noise" | "smooth" | "quantize")
}

/// Names accepted by [`apply`].
pub fn names() -> Vec<&'static str> {
    STANDARD.iter().map(|s| s.name).collect()
}

/// Applies the attack `name` at `level` to `mesh`, drawing any randomness from `seed`.
///
/// Levels: `noise` A in % (e.g. 0.3), `smooth` iterations, `quantize` bits, `simplify` and `crop`
/// the share removed in %; the level of `reorder`, `similarity`, `subdivide-*` and `combined` is
/// ignored. Fails on an unknown name, a level out of range or a mesh without usable faces.
///
/// ```
/// use meshmark::mesh::RawMesh;
/// let tet = RawMesh {
///     positions: vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
///     triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
/// };
/// let fine = meshmark::attack::apply("subdivide-loop", 0.0, &tet, 7).unwrap();
/// assert_eq!(fine.triangles.len(), 16);
/// ```
pub fn apply(name: &str, level: f64, mesh: &RawMesh, seed: u64) -> Result<RawMesh> {
    mesh.validate()?;
    match name {
        "reorder" => Ok(reorder::reorder(mesh, seed)),
        "similarity" => Ok(similarity::similarity(mesh, seed).0),
        "noise" => noise::noise(mesh, check_range(name, level, 0.0, 100.0)?, seed),
        "smooth" => smooth::smooth(mesh, check_int(name, level, 0, 100_000)?),
        "quantize" => quantize::quantize(mesh, check_int(name, level, 1, 40)? as u32),
        "subdivide-midpoint" => subdivide::midpoint(mesh),
        "subdivide-loop" => subdivide::loop_subdivide(mesh),
        "simplify" => simplify::simplify_share(mesh, check_share(name, level)?),
        "crop" => crop::crop(mesh, check_share(name, level)?, seed),
        "combined" => combined(mesh, seed),
        _ => Err(MeshmarkError::InvalidArgument(format!(
            "unknown attack '{name}'; known attacks: {}",
            names().join(", ")
        ))),
    }
}

/// Simplify 50 % + crop 30 % + similarity, each step with its own seed derived from `seed`.
pub fn combined(mesh: &RawMesh, seed: u64) -> Result<RawMesh> {
    let m = simplify::simplify_share(mesh, 50.0)?;
    let m = crop::crop(&m, 30.0, derive_seed(seed, 1))?;
    Ok(similarity::similarity(&m, derive_seed(seed, 2)).0)
}

fn check_range(name: &str, level: f64, lo: f64, hi: f64) -> Result<f64> {
    if level.is_finite() && level >= lo && level <= hi {
        Ok(level)
    } else {
        Err(MeshmarkError::InvalidArgument(format!("attack '{name}': level {level} is outside [{lo}, {hi}]")))
    }
}

fn check_int(name: &str, level: f64, lo: u64, hi: u64) -> Result<u64> {
    let l = check_range(name, level, lo as f64, hi as f64)?;
    if l.fract() != 0.0 {
        return Err(MeshmarkError::InvalidArgument(format!("attack '{name}': level {level} must be a whole number")));
    }
    Ok(l as u64)
}

fn check_share(name: &str, level: f64) -> Result<f64> {
    let l = check_range(name, level, 0.0, 100.0)?;
    if l >= 100.0 {
        return Err(MeshmarkError::InvalidArgument(format!("attack '{name}': cannot remove 100 % of the mesh")));
    }
    Ok(l)
}

/// A sub-seed for step `i` of a composite attack (SplitMix64 finaliser, so nearby seeds differ).
pub fn derive_seed(seed: u64, i: u64) -> u64 {
    let mut z = seed ^ i.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seeded random source of the attacks: ChaCha20, and only arithmetic and `sqrt` on top of
/// it (no `sin`/`ln`, whose last bit may differ between platforms' math libraries), so the same
/// seed draws the same numbers natively and in wasm.
pub struct AttackRng {
    rng: ChaCha20Rng,
}

impl AttackRng {
    /// A stream seeded by `seed`.
    pub fn new(seed: u64) -> AttackRng {
        AttackRng { rng: ChaCha20Rng::seed_from_u64(seed) }
    }

    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// Uniform in [0, 1) with 53 random bits.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [a, b).
    pub fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.unit()
    }

    /// Uniform integer in `0..n` (`n > 0`), without modulo bias.
    pub fn below(&mut self, n: u64) -> u64 {
        let zone = u64::MAX - (u64::MAX % n);
        loop {
            let v = self.next_u64();
            if v < zone {
                return v % n;
            }
        }
    }

    /// A uniformly random unit vector (rejection from the cube, so only `sqrt` is needed).
    pub fn unit_vector(&mut self) -> [f64; 3] {
        loop {
            let v = [self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0)];
            let l2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if l2 > 1e-4 && l2 <= 1.0 {
                let l = l2.sqrt();
                return [v[0] / l, v[1] / l, v[2] / l];
            }
        }
    }

    /// A uniformly random rotation matrix (a uniform unit quaternion by rejection in 4D).
    pub fn rotation(&mut self) -> [[f64; 3]; 3] {
        let q = loop {
            let q =
                [self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0), self.uniform(-1.0, 1.0)];
            let l2: f64 = q.iter().map(|x| x * x).sum();
            if l2 > 1e-4 && l2 <= 1.0 {
                let l = l2.sqrt();
                break q.map(|x| x / l);
            }
        };
        crate::verify::register::quaternion_to_matrix(q)
    }

    /// A random permutation of `0..n` (Fisher–Yates): `p[new] = old`.
    pub fn permutation(&mut self, n: usize) -> Vec<u32> {
        let mut p: Vec<u32> = (0..n as u32).collect();
        for i in (1..n).rev() {
            let j = self.below(i as u64 + 1) as usize;
            p.swap(i, j);
        }
        p
    }
}

/// Undirected edges of a triangle mesh with the faces around each, built by sorting (no hash map,
/// so the numbering is the same on every run and platform).
#[derive(Debug, Clone)]
pub struct EdgeTopology {
    /// Edges `[a, b]` with `a < b`, sorted.
    pub edges: Vec<[u32; 2]>,
    /// Faces of edge `e` are `edge_faces[edge_face_offsets[e]..edge_face_offsets[e + 1]]`.
    pub edge_face_offsets: Vec<usize>,
    /// See `edge_face_offsets`.
    pub edge_faces: Vec<u32>,
    /// For face `f` the edges `(t0,t1)`, `(t1,t2)`, `(t2,t0)`.
    pub face_edges: Vec<[u32; 3]>,
}

impl EdgeTopology {
    /// Builds the topology of `triangles`.
    pub fn new(triangles: &[[u32; 3]]) -> EdgeTopology {
        let mut half: Vec<(u32, u32, u32, u8)> = Vec::with_capacity(triangles.len() * 3);
        for (f, t) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                half.push((a.min(b), a.max(b), f as u32, k as u8));
            }
        }
        half.sort_unstable();
        let mut edges = Vec::new();
        let mut offsets = vec![0usize];
        let mut faces = Vec::with_capacity(half.len());
        let mut face_edges = vec![[0u32; 3]; triangles.len()];
        for (i, &(a, b, f, k)) in half.iter().enumerate() {
            if i == 0 || (half[i - 1].0, half[i - 1].1) != (a, b) {
                if i > 0 {
                    offsets.push(faces.len());
                }
                edges.push([a, b]);
            }
            faces.push(f);
            face_edges[f as usize][k as usize] = (edges.len() - 1) as u32;
        }
        offsets.push(faces.len());
        if edges.is_empty() {
            offsets = vec![0];
        }
        EdgeTopology { edges, edge_face_offsets: offsets, edge_faces: faces, face_edges }
    }

    /// Faces around edge `e`.
    pub fn faces_of(&self, e: usize) -> &[u32] {
        &self.edge_faces[self.edge_face_offsets[e]..self.edge_face_offsets[e + 1]]
    }

    /// For each of `n` vertices, whether it lies on an edge with other than two faces (a boundary
    /// or non-manifold edge).
    pub fn boundary_vertices(&self, n: usize) -> Vec<bool> {
        let mut b = vec![false; n];
        for (e, ab) in self.edges.iter().enumerate() {
            if self.faces_of(e).len() != 2 {
                b[ab[0] as usize] = true;
                b[ab[1] as usize] = true;
            }
        }
        b
    }
}

/// Moves the welded vertices of `mesh` to `welded_positions` and returns the raw mesh, faces
/// and vertex order unchanged (seam duplicates move together; unreferenced vertices stay put).
pub(crate) fn unweld(mesh: &RawMesh, w: &WeldedMesh, welded_positions: &[[f64; 3]]) -> RawMesh {
    RawMesh { positions: w.unweld(&mesh.positions, welded_positions), triangles: mesh.triangles.clone() }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_names_and_bad_levels_are_errors() {
        let tet = RawMesh {
            positions: vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        };
        assert!(apply("melt", 1.0, &tet, 0).is_err());
        assert!(apply("smooth", 2.5, &tet, 0).is_err());
        assert!(apply("crop", 100.0, &tet, 0).is_err());
        assert!(apply("noise", f64::NAN, &tet, 0).is_err());
        assert!(apply("quantize", 0.0, &tet, 0).is_err());
    }

    #[test]
    fn edge_topology_of_a_tetrahedron() {
        let t = EdgeTopology::new(&[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]);
        assert_eq!(t.edges.len(), 6);
        assert!((0..6).all(|e| t.faces_of(e).len() == 2));
        assert!(t.boundary_vertices(4).iter().all(|&b| !b));
    }
}

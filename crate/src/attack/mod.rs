//! The attack suite (Wang et al. 2010 benchmark, plus cropping; defined in docs/attacks.md): one entry point,
//! [`apply`], by name and level, every attack deterministic given a seed. This file owns the
//! dispatcher, the standard levels, the seeded random source and the edge topology the attacks share.
//!
//! Attacks that only move vertices (`similarity`, `noise`, `smooth`, `quantize`) return the input's
//! vertex list in the input's order and its faces unchanged, so a caller can write the result back
//! into the original file. The others return a new (welded) mesh.

use crate::error::{MeshmarkError, Result};
use crate::mesh::{RawMesh, WeldedMesh};

pub mod collude;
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

/// Every attack with its standard levels (docs/attacks.md), in benchmark order.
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
}

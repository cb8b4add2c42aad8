//! Admitting a mesh: reading and welding a file, checking the scheme's name and the mesh's size
//! before any large allocation, and building the spectral model a scheme needs.

use super::heap;
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::{weld_or_reduce, weld_or_reduce_as, RawMesh, Structure, WeldedMesh};
use crate::schemes::robust;
use crate::spectral::{Model, ModelPlan, DEFAULT_PATCH_SIZE};

/// Name of the default scheme.
pub const DEFAULT_SCHEME: &str = "robust";

/// Reads and welds a file.
pub fn load(name: &str, bytes: &[u8]) -> Result<(io::Document, WeldedMesh)> {
    let doc = io::read(name, bytes)?;
    let welded = WeldedMesh::weld(doc.mesh())?;
    Ok((doc, welded))
}

/// Checks the scheme name and returns it.
pub(super) fn scheme_name(scheme: Option<&str>) -> Result<&'static str> {
    match scheme.unwrap_or(DEFAULT_SCHEME) {
        "classic" => Ok("classic"),
        "robust" => Ok("robust"),
        other => Err(MeshmarkError::InvalidArgument(format!("unknown scheme '{other}'; available: robust, classic"))),
    }
}

/// The mesh `scheme` works on: for the robust scheme, the proxy of a mesh of more than
/// [`REDUCE_ABOVE`](crate::mesh::REDUCE_ABOVE) welded vertices (its mark is computed there and
/// carried to every vertex); otherwise, and for the classic scheme, the welded mesh.
pub(super) fn weld_for(scheme: &str, raw: &RawMesh) -> Result<WeldedMesh> {
    if cfg!(target_arch = "wasm32") && scheme == "robust" && raw.positions.len() > WASM_RAW_VERTEX_LIMIT {
        return Err(MeshmarkError::TooLarge { vertices: raw.positions.len(), limit: WASM_RAW_VERTEX_LIMIT });
    }
    match scheme {
        "classic" => WeldedMesh::weld(raw),
        _ => weld_or_reduce(raw),
    }
}

/// The mesh `scheme` works on under the legacy structure, for reading marks made with it:
/// `None` when `current` (the same raw mesh from [`weld_for`]) is a proxy, which has one
/// structure only, or when the raw mesh does not weld.
pub(super) fn legacy_for(scheme: &str, raw: &RawMesh, current: &WeldedMesh) -> Option<WeldedMesh> {
    if current.reduction().is_some() {
        return None;
    }
    match scheme {
        "classic" => WeldedMesh::weld_as(raw, Structure::Legacy),
        _ => weld_or_reduce_as(raw, Structure::Legacy),
    }
    .ok()
    .filter(|w| w.reduction().is_none())
}

/// The harmonics a scheme keeps per patch: every one for `classic`, the low band for `robust`.
pub(super) fn harmonics_for(scheme: &str) -> crate::spectral::Harmonics {
    match scheme {
        "classic" => None,
        _ => Some(robust::params::harmonics_needed),
    }
}

/// Largest welded vertex count each scheme takes in WebAssembly, whose memory ends at 4 GB: the
/// robust scheme keeps about 2 KB per vertex at its peak, the classic one a dense basis of 4 KB
/// per vertex. Natively there is no limit.
pub const WASM_VERTEX_LIMITS: [(&str, usize); 2] = [("robust", 1_500_000), ("classic", 250_000)];

/// Largest raw vertex count (as the file has them) the robust scheme takes in WebAssembly. Past
/// [`REDUCE_ABOVE`](crate::mesh::REDUCE_ABOVE) welded vertices it marks a proxy, and what it
/// holds is the file's own arrays: about 190 bytes per vertex at the peak of an embed of a
/// 10 M-vertex binary PLY (the bytes, the parsed mesh, the marked positions and the written
/// file), so 15 M stays under 3 GB of the 4 GB.
pub const WASM_RAW_VERTEX_LIMIT: usize = 15_000_000;

/// Refuses a mesh of `vertices` (welded) that `scheme` cannot hold within `limits`, before any
/// large allocation; `limits` is [`WASM_VERTEX_LIMITS`] in wasm and empty natively.
pub(super) fn check_size(scheme: &str, vertices: usize, limits: &[(&str, usize)]) -> Result<()> {
    match limits.iter().find(|(s, _)| *s == scheme) {
        Some(&(_, limit)) if vertices > limit => Err(MeshmarkError::TooLarge { vertices, limit }),
        _ => Ok(()),
    }
}

/// Admits a welded mesh of `vertices` for `scheme`: refused beyond the size limits, else its
/// working memory is taken ahead ([`heap::reserve_for`]), so a refused mesh grows nothing.
pub(super) fn admit(scheme: &str, vertices: usize) -> Result<()> {
    check_size(scheme, vertices, size_limits())?;
    heap::reserve_for(vertices);
    Ok(())
}

pub(super) fn size_limits() -> &'static [(&'static str, usize)] {
    if cfg!(target_arch = "wasm32") {
        &WASM_VERTEX_LIMITS
    } else {
        &[]
    }
}

/// The model a scheme needs: every harmonic for `classic`, the low band for `robust`; with the
/// same mesh under the legacy structure beside it when `legacy` is given (see [`legacy_for`]).
pub(super) fn model_for(scheme: &str, mesh: WeldedMesh, legacy: Option<WeldedMesh>) -> Result<Model> {
    plan_for(scheme, mesh, legacy)?.finish(&mut |_, _| {})
}

/// [`model_for`] with its bases still to compute.
pub(super) fn plan_for(scheme: &str, mesh: WeldedMesh, legacy: Option<WeldedMesh>) -> Result<ModelPlan> {
    admit(scheme, mesh.vertex_count())?;
    let plan = ModelPlan::new(mesh, DEFAULT_PATCH_SIZE, harmonics_for(scheme));
    Ok(match legacy {
        Some(l) => plan.with_legacy(l),
        None => plan,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_messages_give_the_raw_limit() {
        assert_eq!(crate::error::RAW_VERTEX_LIMIT, WASM_RAW_VERTEX_LIMIT);
    }

    #[test]
    fn meshes_beyond_the_wasm_limits_are_refused_before_any_work() {
        assert!(check_size("robust", 1_500_000, &WASM_VERTEX_LIMITS).is_ok());
        let e = check_size("robust", 5_000_000, &WASM_VERTEX_LIMITS).unwrap_err();
        assert_eq!(e.code(), "TOO_LARGE");
        assert!(e.to_string().contains("5000000 vertices"), "{e}");
        assert!(check_size("classic", 300_000, &WASM_VERTEX_LIMITS).is_err());
        // Natively nothing is refused.
        assert!(check_size("robust", 50_000_000, size_limits()).is_ok());
    }
}

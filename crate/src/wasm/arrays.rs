//! One-call operations on meshes given as flat arrays, and the patch job a worker solves for a
//! [`PreparedModel`].

use super::boundary::{js_err, ProgressCallback};
use super::{MeshOutput, PreparedModel};
use crate::error::MeshmarkError;
use wasm_bindgen::prelude::*;

/// Marks a mesh given as arrays (`positions` x, y, z per vertex; `indices` three per triangle):
/// returns new positions for the same vertices, in the same order, and the report.
#[wasm_bindgen(js_name = embedMesh)]
pub fn embed_mesh(
    positions: &[f64],
    indices: &[u32],
    key: &str,
    message: &str,
    strength: Option<f64>,
    scheme: Option<String>,
    progress: Option<ProgressCallback>,
) -> Result<MeshOutput, JsError> {
    PreparedModel::from_mesh(positions, indices, scheme)?.embed_positions(key, message, strength, progress)
}

/// Reads a mark from a mesh given as arrays, blind or (with `original_positions` and
/// `original_indices`) against the original; returns JSON as `extractFile` does.
#[wasm_bindgen(js_name = extractMesh)]
#[allow(clippy::too_many_arguments)]
pub fn extract_mesh(
    positions: &[f64],
    indices: &[u32],
    key: &str,
    original_positions: Option<Vec<f64>>,
    original_indices: Option<Vec<u32>>,
    message: Option<String>,
    scheme: Option<String>,
    progress: Option<ProgressCallback>,
) -> Result<String, JsError> {
    match (original_positions, original_indices) {
        (Some(op), Some(oi)) => {
            PreparedModel::from_mesh(&op, &oi, scheme)?.extract_mesh(positions, indices, key, message, progress)
        }
        (None, None) => PreparedModel::from_mesh(positions, indices, scheme)?.extract_blind(key, message, progress),
        _ => {
            Err(js_err(MeshmarkError::InvalidArgument("the original needs both its positions and its indices".into())))
        }
    }
}

/// Solves one patch job (from `PreparedModel.patchJob`) and returns the flat basis for
/// `PreparedModel.installBasis`: what a worker runs, with its own instance of this module, to
/// share the spectral work. The result is the same bits as the main thread's own computation.
#[wasm_bindgen(js_name = solvePatchJob)]
pub fn solve_patch_job(job: &[u32]) -> Result<Vec<f64>, JsError> {
    crate::spectral::PatchJob::decode(job).and_then(|j| j.solve()).map_err(js_err)
}

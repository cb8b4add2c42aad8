//! What crosses the JS boundary and how: errors as "[CODE] message" exceptions, reports as JSON
//! text, meshes as flat arrays, a `.gltf`'s sibling files packed flat, and the progress callback.

use crate::error::MeshmarkError;
use crate::mesh::RawMesh;
use crate::pipeline::{EmbedOptions, ExtractOptions};
use wasm_bindgen::prelude::*;

pub(super) fn js_err(e: MeshmarkError) -> JsError {
    JsError::new(&format!("[{}] {}", e.code(), e))
}

/// Sibling files packed flat for the boundary: names as a JSON array of strings, contents
/// concatenated, and each content's length. All three absent: no siblings.
pub(super) fn unpack_siblings(
    names: Option<String>,
    bytes: Option<Vec<u8>>,
    lengths: Option<Vec<u32>>,
) -> Result<Vec<(String, Vec<u8>)>, MeshmarkError> {
    let bad = |m: &str| MeshmarkError::InvalidArgument(format!("siblings: {m}"));
    let Some(names) = names.filter(|n| !n.is_empty()) else { return Ok(Vec::new()) };
    let names: Vec<String> = serde_json::from_str(&names).map_err(|_| bad("names must be a JSON array of strings"))?;
    let bytes = bytes.unwrap_or_default();
    let lengths = lengths.unwrap_or_default();
    if lengths.len() != names.len() {
        return Err(bad("one length per name is needed"));
    }
    let mut out = Vec::with_capacity(names.len());
    let mut at = 0usize;
    for (name, len) in names.into_iter().zip(lengths) {
        let end = at
            .checked_add(len as usize)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| bad("lengths exceed the bytes"))?;
        out.push((name, bytes[at..end].to_vec()));
        at = end;
    }
    if at != bytes.len() {
        return Err(bad("lengths do not add up to the bytes"));
    }
    Ok(out)
}

#[wasm_bindgen]
extern "C" {
    /// A JS function called as `(phase, done, total)` while a long operation runs, e.g.
    /// `("spectra", 12, 70)`; what it returns or throws is ignored.
    #[wasm_bindgen(typescript_type = "(phase: string, done: number, total: number) => void")]
    pub type ProgressCallback;

    #[wasm_bindgen(method, catch, js_name = call)]
    fn call3(this: &ProgressCallback, ctx: &JsValue, phase: &str, done: u32, total: u32) -> Result<JsValue, JsValue>;
}

/// Calls `callback` (when there is one) as a [`pipeline::Progress`].
pub(super) fn reporter(callback: &Option<ProgressCallback>) -> impl FnMut(&str, usize, usize) + '_ {
    move |phase, done, total| {
        if let Some(f) = callback {
            // A throwing callback must not unwind through the core; its error is dropped.
            let _ = f.call3(&JsValue::NULL, phase, done as u32, total as u32);
        }
    }
}

pub(super) fn json<T: serde::Serialize>(value: &T) -> Result<String, JsError> {
    serde_json::to_string(value).map_err(|e| JsError::new(&e.to_string()))
}

/// A mesh given as flat arrays: `positions` (x, y, z per vertex) and `indices` (three per triangle).
pub(super) fn raw_mesh(positions: &[f64], indices: &[u32]) -> Result<RawMesh, MeshmarkError> {
    if !positions.len().is_multiple_of(3) || !indices.len().is_multiple_of(3) {
        return Err(MeshmarkError::InvalidArgument(format!(
            "positions ({}) and indices ({}) must both hold a multiple of 3 numbers",
            positions.len(),
            indices.len()
        )));
    }
    let raw = RawMesh {
        positions: positions.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
        triangles: indices.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(),
    };
    raw.validate()?;
    Ok(raw)
}

pub(super) fn flat(positions: &[[f64; 3]]) -> Vec<f64> {
    positions.iter().flatten().copied().collect()
}

pub(super) fn extract_options(key: &str, message: Option<String>, scheme: &str) -> ExtractOptions {
    ExtractOptions {
        key: key.to_string(),
        original: None,
        message: message.filter(|m| !m.is_empty()),
        scheme: Some(scheme.to_string()),
    }
}

pub(super) fn embed_options(key: &str, message: &str, strength: Option<f64>, scheme: &str) -> EmbedOptions {
    EmbedOptions {
        key: key.to_string(),
        message: message.to_string(),
        strength: strength.filter(|s| !s.is_nan()),
        scheme: Some(scheme.to_string()),
    }
}

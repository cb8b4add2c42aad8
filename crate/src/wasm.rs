//! wasm-bindgen bindings: thin wrappers over [`crate::pipeline`]. Meshes and files cross as
//! bytes, reports as JSON text; every error becomes a JS exception "[CODE] message", never a trap.

use crate::error::MeshmarkError;
use crate::pipeline::{self, EmbedOptions, ExtractOptions};
use wasm_bindgen::prelude::*;

fn js_err(e: MeshmarkError) -> JsError {
    JsError::new(&format!("[{}] {}", e.code(), e))
}

/// Result of an embed: the marked file and its report.
#[wasm_bindgen]
pub struct EmbedOutput {
    bytes: Vec<u8>,
    report: String,
}

#[wasm_bindgen]
impl EmbedOutput {
    /// The marked file's bytes (moved out; a second call returns an empty array).
    #[wasm_bindgen(js_name = takeBytes)]
    pub fn take_bytes(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.bytes)
    }

    /// The embed report as JSON (see `pipeline::EmbedReport`).
    #[wasm_bindgen(getter)]
    pub fn report(&self) -> String {
        self.report.clone()
    }
}

/// Embeds a mark into a mesh file. `strength` NaN or undefined and `scheme` empty pick defaults.
#[wasm_bindgen(js_name = embedFile)]
pub fn embed_file(
    bytes: &[u8],
    name: &str,
    key: &str,
    message: &str,
    strength: Option<f64>,
    scheme: Option<String>,
) -> Result<EmbedOutput, JsError> {
    let opts = EmbedOptions {
        key: key.to_string(),
        message: message.to_string(),
        strength: strength.filter(|s| !s.is_nan()),
        scheme: scheme.filter(|s| !s.is_empty()),
    };
    let (bytes, report) = pipeline::embed_file(name, bytes, &opts).map_err(js_err)?;
    let report = serde_json::to_string(&report).map_err(|e| JsError::new(&e.to_string()))?;
    Ok(EmbedOutput { bytes, report })
}

/// Extracts a mark from a suspect file, optionally against the original; returns JSON.
#[wasm_bindgen(js_name = extractFile)]
#[allow(clippy::too_many_arguments)]
pub fn extract_file(
    bytes: &[u8],
    name: &str,
    key: &str,
    original_bytes: Option<Vec<u8>>,
    original_name: Option<String>,
    message: Option<String>,
    scheme: Option<String>,
) -> Result<String, JsError> {
    let original = match (original_bytes, original_name) {
        (Some(b), Some(n)) => Some((n, b)),
        (Some(b), None) => Some((name.to_string(), b)),
        _ => None,
    };
    let opts = ExtractOptions {
        key: key.to_string(),
        original,
        message: message.filter(|m| !m.is_empty()),
        scheme: scheme.filter(|s| !s.is_empty()),
    };
    let report = pipeline::extract_file(name, bytes, &opts).map_err(js_err)?;
    serde_json::to_string(&report).map_err(|e| JsError::new(&e.to_string()))
}

/// The core's version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
}

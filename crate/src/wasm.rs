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

/// Result of an attack: the attacked file and its report.
#[wasm_bindgen]
pub struct AttackOutput {
    bytes: Vec<u8>,
    report: String,
}

#[wasm_bindgen]
impl AttackOutput {
    /// The attacked file's bytes (moved out; a second call returns an empty array).
    #[wasm_bindgen(js_name = takeBytes)]
    pub fn take_bytes(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.bytes)
    }

    /// The attack report as JSON (see `attack::file::AttackReport`).
    #[wasm_bindgen(getter)]
    pub fn report(&self) -> String {
        self.report.clone()
    }
}

/// Applies one attack of the suite to a mesh file. `seed` must be a whole number in [0, 2^53);
/// `out_name` (optional) picks the output format by its extension.
#[wasm_bindgen(js_name = attackFile)]
pub fn attack_file(
    bytes: &[u8],
    name: &str,
    attack: &str,
    level: f64,
    seed: f64,
    out_name: Option<String>,
) -> Result<AttackOutput, JsError> {
    if !((0.0..9_007_199_254_740_992.0).contains(&seed) && seed.fract() == 0.0) {
        return Err(js_err(MeshmarkError::InvalidArgument(format!(
            "attack seed must be a whole number in [0, 2^53), got {seed}"
        ))));
    }
    let (bytes, report) =
        crate::attack::file::attack_file(name, bytes, attack, level, seed as u64, out_name.as_deref())
            .map_err(js_err)?;
    let report = serde_json::to_string(&report).map_err(|e| JsError::new(&e.to_string()))?;
    Ok(AttackOutput { bytes, report })
}

/// The attack suite as JSON: `[{ "name", "levels", "unit" }]` in benchmark order.
#[wasm_bindgen(js_name = attackSuite)]
pub fn attack_suite() -> String {
    let list: Vec<serde_json::Value> = crate::attack::STANDARD
        .iter()
        .map(|s| serde_json::json!({ "name": s.name, "levels": s.levels, "unit": s.unit }))
        .collect();
    serde_json::Value::Array(list).to_string()
}

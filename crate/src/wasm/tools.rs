//! The rest of the surface: the core's version, the attack suite (list and apply) and the phase
//! profile of `npm run bench -- --profile`.

use super::boundary::{js_err, json};
use super::FileOutput;
use crate::error::MeshmarkError;
use wasm_bindgen::prelude::*;

/// The core's version.
#[wasm_bindgen]
pub fn version() -> String {
    env!("CARGO_PKG_VERSION").to_string()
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
) -> Result<FileOutput, JsError> {
    if !((0.0..9_007_199_254_740_992.0).contains(&seed) && seed.fract() == 0.0) {
        return Err(js_err(MeshmarkError::InvalidArgument(format!(
            "attack seed must be a whole number in [0, 2^53), got {seed}"
        ))));
    }
    let (bytes, report) =
        crate::attack::file::attack_file(name, bytes, attack, level, seed as u64, out_name.as_deref())
            .map_err(js_err)?;
    let main_name = out_name.filter(|n| !n.is_empty()).unwrap_or_else(|| name.to_string());
    Ok(FileOutput { bytes, report: json(&report)?, extra: Vec::new(), main_name })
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

#[wasm_bindgen]
extern "C" {
    /// The host's monotonic clock in milliseconds (browsers and Node both have it).
    #[wasm_bindgen(js_namespace = performance, js_name = now)]
    fn performance_now() -> f64;
}

/// Times each phase of an embed, a blind read and an informed read of the file with the default
/// scheme; returns JSON `[{ "operation", "phase", "seconds" }]` (for `npm run bench -- --profile`).
#[wasm_bindgen(js_name = profileFile)]
pub fn profile_file(bytes: &[u8], name: &str) -> Result<String, JsError> {
    let mut clock = || performance_now() / 1000.0;
    let phases = crate::pipeline::profile::profile(name, bytes, &mut clock).map_err(js_err)?;
    json(&phases)
}

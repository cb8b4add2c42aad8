//! wasm-bindgen bindings: thin wrappers over [`crate::pipeline`]. Meshes and files cross as
//! bytes, reports as JSON text; every error becomes a JS exception "[CODE] message", never a trap.

use crate::error::MeshmarkError;
use crate::pipeline::{self, EmbedOptions, ExtractOptions};
use wasm_bindgen::prelude::*;

fn js_err(e: MeshmarkError) -> JsError {
    JsError::new(&format!("[{}] {}", e.code(), e))
}

/// Sibling files packed flat for the boundary: names as a JSON array of strings, contents
/// concatenated, and each content's length. All three absent: no siblings.
fn unpack_siblings(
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

/// Result of an embed: the marked file(s) and the report.
#[wasm_bindgen]
pub struct EmbedOutput {
    bytes: Vec<u8>,
    report: String,
    /// Files after the main one (a `.gltf`'s rewritten buffers).
    extra: Vec<(String, Vec<u8>)>,
    main_name: String,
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

    /// The main output file's name (the `outputName` given, or `<stem>.marked.<ext>`).
    #[wasm_bindgen(getter, js_name = mainName)]
    pub fn main_name(&self) -> String {
        self.main_name.clone()
    }

    /// How many files follow the main one (rewritten external buffers of a `.gltf`).
    #[wasm_bindgen(getter, js_name = extraCount)]
    pub fn extra_count(&self) -> usize {
        self.extra.len()
    }

    /// The name of extra file `i`.
    #[wasm_bindgen(js_name = extraName)]
    pub fn extra_name(&self, i: usize) -> String {
        self.extra.get(i).map(|f| f.0.clone()).unwrap_or_default()
    }

    /// The bytes of extra file `i` (moved out; a second call returns an empty array).
    #[wasm_bindgen(js_name = takeExtra)]
    pub fn take_extra(&mut self, i: usize) -> Vec<u8> {
        self.extra.get_mut(i).map(|f| std::mem::take(&mut f.1)).unwrap_or_default()
    }
}

/// Embeds a mark into a mesh file. `strength` NaN or undefined and `scheme` empty pick defaults.
/// Optional trailing arguments: the files a `.gltf` refers to (`sibling_names` a JSON array,
/// `sibling_bytes` their contents concatenated, `sibling_lengths` each length) and the main
/// output's name, which names rewritten buffers (`<stem>.bin`).
#[wasm_bindgen(js_name = embedFile)]
#[allow(clippy::too_many_arguments)]
pub fn embed_file(
    bytes: &[u8],
    name: &str,
    key: &str,
    message: &str,
    strength: Option<f64>,
    scheme: Option<String>,
    sibling_names: Option<String>,
    sibling_bytes: Option<Vec<u8>>,
    sibling_lengths: Option<Vec<u32>>,
    output_name: Option<String>,
) -> Result<EmbedOutput, JsError> {
    let opts = EmbedOptions {
        key: key.to_string(),
        message: message.to_string(),
        strength: strength.filter(|s| !s.is_nan()),
        scheme: scheme.filter(|s| !s.is_empty()),
    };
    let siblings = unpack_siblings(sibling_names, sibling_bytes, sibling_lengths).map_err(js_err)?;
    let main_name = output_name.filter(|n| !n.is_empty()).unwrap_or_else(|| {
        let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
        match base.rsplit_once('.') {
            Some((s, e)) => format!("{s}.marked.{e}"),
            None => format!("{base}.marked"),
        }
    });
    let (files, report) = pipeline::embed_files(name, bytes, &siblings, &main_name, &opts).map_err(js_err)?;
    let report = serde_json::to_string(&report).map_err(|e| JsError::new(&e.to_string()))?;
    let mut files = files.into_iter();
    let main = files.next().expect("the main file is always written");
    Ok(EmbedOutput { bytes: main.bytes, report, extra: files.map(|f| (f.name, f.bytes)).collect(), main_name })
}

/// Extracts a mark from a suspect file, optionally against the original; returns JSON.
/// Optional trailing arguments: the suspect's and then the original's sibling files, packed as
/// for [`embed_file`].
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
    sibling_names: Option<String>,
    sibling_bytes: Option<Vec<u8>>,
    sibling_lengths: Option<Vec<u32>>,
    original_sibling_names: Option<String>,
    original_sibling_bytes: Option<Vec<u8>>,
    original_sibling_lengths: Option<Vec<u32>>,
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
    let siblings = unpack_siblings(sibling_names, sibling_bytes, sibling_lengths).map_err(js_err)?;
    let original_siblings =
        unpack_siblings(original_sibling_names, original_sibling_bytes, original_sibling_lengths).map_err(js_err)?;
    let report = pipeline::extract_files(name, bytes, &siblings, &original_siblings, &opts).map_err(js_err)?;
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
    let phases = crate::profile::profile(name, bytes, &mut clock).map_err(js_err)?;
    serde_json::to_string(&phases).map_err(|e| JsError::new(&e.to_string()))
}

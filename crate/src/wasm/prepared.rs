//! wasm-bindgen bindings: thin wrappers over [`crate::pipeline`]. Meshes and files cross as
//! bytes, reports as JSON text; every error becomes a JS exception "[CODE] message", never a trap.

use crate::error::MeshmarkError;
use crate::mesh::RawMesh;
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
/// `sibling_bytes` their contents concatenated, `sibling_lengths` each length), the main
/// output's name, which names rewritten buffers (`<stem>.bin`), and a progress callback.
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
    progress: Option<ProgressCallback>,
) -> Result<EmbedOutput, JsError> {
    let mut prepared = PreparedModel::from_file(bytes, name, scheme, sibling_names, sibling_bytes, sibling_lengths)?;
    let output_name = output_name.filter(|n| !n.is_empty()).unwrap_or_else(|| pipeline::marked_name(name));
    prepared.embed_file(key, message, strength, Some(output_name), progress)
}

/// Extracts a mark from a suspect file, optionally against the original; returns JSON.
/// Optional trailing arguments: the suspect's and then the original's sibling files, packed as
/// for [`embed_file`], and a progress callback.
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
    progress: Option<ProgressCallback>,
) -> Result<String, JsError> {
    match original_bytes {
        Some(obytes) => {
            let oname = original_name.unwrap_or_else(|| name.to_string());
            let mut original = PreparedModel::from_file(
                &obytes,
                &oname,
                scheme,
                original_sibling_names,
                original_sibling_bytes,
                original_sibling_lengths,
            )?;
            original.extract_file(bytes, name, key, message, sibling_names, sibling_bytes, sibling_lengths, progress)
        }
        None => PreparedModel::from_file(bytes, name, scheme, sibling_names, sibling_bytes, sibling_lengths)?
            .extract_blind(key, message, progress),
    }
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
fn reporter(callback: &Option<ProgressCallback>) -> impl FnMut(&str, usize, usize) + '_ {
    move |phase, done, total| {
        if let Some(f) = callback {
            // A throwing callback must not unwind through the core; its error is dropped.
            let _ = f.call3(&JsValue::NULL, phase, done as u32, total as u32);
        }
    }
}

fn json<T: serde::Serialize>(value: &T) -> Result<String, JsError> {
    serde_json::to_string(value).map_err(|e| JsError::new(&e.to_string()))
}

/// A mesh given as flat arrays: `positions` (x, y, z per vertex) and `indices` (three per triangle).
fn raw_mesh(positions: &[f64], indices: &[u32]) -> Result<RawMesh, MeshmarkError> {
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

fn flat(positions: &[[f64; 3]]) -> Vec<f64> {
    positions.iter().flatten().copied().collect()
}

fn extract_options(key: &str, message: Option<String>, scheme: &str) -> ExtractOptions {
    ExtractOptions {
        key: key.to_string(),
        original: None,
        message: message.filter(|m| !m.is_empty()),
        scheme: Some(scheme.to_string()),
    }
}

fn embed_options(key: &str, message: &str, strength: Option<f64>, scheme: &str) -> EmbedOptions {
    EmbedOptions {
        key: key.to_string(),
        message: message.to_string(),
        strength: strength.filter(|s| !s.is_nan()),
        scheme: Some(scheme.to_string()),
    }
}

/// Result of marking a mesh given as arrays: its new positions and the report.
#[wasm_bindgen]
pub struct MeshOutput {
    positions: Vec<f64>,
    report: String,
}

#[wasm_bindgen]
impl MeshOutput {
    /// The marked positions, x, y, z per input vertex (moved out; a second call returns an
    /// empty array).
    #[wasm_bindgen(js_name = takePositions)]
    pub fn take_positions(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.positions)
    }

    /// The embed report as JSON (see `pipeline::EmbedReport`; `format` is empty).
    #[wasm_bindgen(getter)]
    pub fn report(&self) -> String {
        self.report.clone()
    }
}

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

/// A mesh read and partitioned once, for many operations: marking one copy per recipient (the
/// spectral work is done once), reading many suspects against it as the original, or reading it
/// blind. Its patch bases can be computed by workers: give each `patchJob(i)` to
/// `solvePatchJob` in any instance and hand the result to `installBasis(i, ...)`; whatever is
/// not installed is computed here when first needed (or by `computeBases`).
#[wasm_bindgen]
pub struct PreparedModel {
    inner: pipeline::Prepared,
}

#[wasm_bindgen]
impl PreparedModel {
    /// Reads and partitions a mesh file (siblings packed as for `embedFile`); `scheme` empty or
    /// undefined picks the default.
    #[wasm_bindgen(js_name = fromFile)]
    pub fn from_file(
        bytes: &[u8],
        name: &str,
        scheme: Option<String>,
        sibling_names: Option<String>,
        sibling_bytes: Option<Vec<u8>>,
        sibling_lengths: Option<Vec<u32>>,
    ) -> Result<PreparedModel, JsError> {
        let siblings = unpack_siblings(sibling_names, sibling_bytes, sibling_lengths).map_err(js_err)?;
        let scheme = scheme.filter(|s| !s.is_empty());
        let inner = pipeline::Prepared::from_file(name, bytes, &siblings, scheme.as_deref()).map_err(js_err)?;
        Ok(PreparedModel { inner })
    }

    /// Partitions a mesh given as arrays (`positions` x, y, z per vertex; `indices` three per
    /// triangle).
    #[wasm_bindgen(js_name = fromMesh)]
    pub fn from_mesh(positions: &[f64], indices: &[u32], scheme: Option<String>) -> Result<PreparedModel, JsError> {
        let raw = raw_mesh(positions, indices).map_err(js_err)?;
        let scheme = scheme.filter(|s| !s.is_empty());
        let inner = pipeline::Prepared::from_mesh(raw, scheme.as_deref()).map_err(js_err)?;
        Ok(PreparedModel { inner })
    }

    /// The scheme it was prepared for.
    #[wasm_bindgen(getter)]
    pub fn scheme(&self) -> String {
        self.inner.scheme().to_string()
    }

    /// Number of patches.
    #[wasm_bindgen(getter, js_name = patchCount)]
    pub fn patch_count(&self) -> usize {
        self.inner.patch_count()
    }

    /// Vertices after welding.
    #[wasm_bindgen(getter, js_name = weldedVertices)]
    pub fn welded_vertices(&self) -> usize {
        self.inner.welded().vertex_count()
    }

    /// Patch `i`'s job for `solvePatchJob`; empty once the bases are all computed.
    #[wasm_bindgen(js_name = patchJob)]
    pub fn patch_job(&mut self, i: usize) -> Result<Vec<u32>, JsError> {
        match self.inner.plan() {
            Some(plan) => plan.job(i).map(|j| j.encode()).map_err(js_err),
            None => Ok(Vec::new()),
        }
    }

    /// Installs patch `i`'s basis as `solvePatchJob` returned it for `patchJob(i)`; checked.
    #[wasm_bindgen(js_name = installBasis)]
    pub fn install_basis(&mut self, i: usize, basis: &[f64]) -> Result<(), JsError> {
        match self.inner.plan() {
            Some(plan) => plan.install(i, basis).map_err(js_err),
            None => Ok(()),
        }
    }

    /// Computes every basis not installed yet, reporting `("spectra", done, total)`.
    #[wasm_bindgen(js_name = computeBases)]
    pub fn compute_bases(&mut self, progress: Option<ProgressCallback>) -> Result<(), JsError> {
        self.inner.model(&mut reporter(&progress)).map(|_| ()).map_err(js_err)
    }

    /// Marks one copy of the prepared file with `message` under `key` and writes it in the
    /// file's format (`outputName` as for `embedFile`).
    #[wasm_bindgen(js_name = embedFile)]
    pub fn embed_file(
        &mut self,
        key: &str,
        message: &str,
        strength: Option<f64>,
        output_name: Option<String>,
        progress: Option<ProgressCallback>,
    ) -> Result<EmbedOutput, JsError> {
        let opts = embed_options(key, message, strength, self.inner.scheme());
        let main_name =
            output_name.filter(|n| !n.is_empty()).unwrap_or_else(|| pipeline::marked_name(self.inner.name()));
        let (files, report) = self.inner.embed_files(&opts, &main_name, &mut reporter(&progress)).map_err(js_err)?;
        let report = json(&report)?;
        let mut files = files.into_iter();
        let main = files.next().expect("the main file is always written");
        Ok(EmbedOutput { bytes: main.bytes, report, extra: files.map(|f| (f.name, f.bytes)).collect(), main_name })
    }

    /// Marks one copy and returns its positions (x, y, z per input vertex, input order).
    #[wasm_bindgen(js_name = embedPositions)]
    pub fn embed_positions(
        &mut self,
        key: &str,
        message: &str,
        strength: Option<f64>,
        progress: Option<ProgressCallback>,
    ) -> Result<MeshOutput, JsError> {
        let opts = embed_options(key, message, strength, self.inner.scheme());
        let (positions, report) = self.inner.embed_positions(&opts, &mut reporter(&progress)).map_err(js_err)?;
        Ok(MeshOutput { positions: flat(&positions), report: json(&report)? })
    }

    /// Reads this mesh as a suspect, blind; JSON as `extractFile` returns.
    #[wasm_bindgen(js_name = extractBlind)]
    pub fn extract_blind(
        &mut self,
        key: &str,
        message: Option<String>,
        progress: Option<ProgressCallback>,
    ) -> Result<String, JsError> {
        let opts = extract_options(key, message, self.inner.scheme());
        json(&self.inner.extract_blind(&opts, &mut reporter(&progress)).map_err(js_err)?)
    }

    /// Reads a suspect file against this mesh as the original; JSON as `extractFile` returns.
    #[wasm_bindgen(js_name = extractFile)]
    #[allow(clippy::too_many_arguments)]
    pub fn extract_file(
        &mut self,
        bytes: &[u8],
        name: &str,
        key: &str,
        message: Option<String>,
        sibling_names: Option<String>,
        sibling_bytes: Option<Vec<u8>>,
        sibling_lengths: Option<Vec<u32>>,
        progress: Option<ProgressCallback>,
    ) -> Result<String, JsError> {
        let siblings = unpack_siblings(sibling_names, sibling_bytes, sibling_lengths).map_err(js_err)?;
        let suspect = crate::io::read_set(name, bytes, &siblings).map_err(js_err)?;
        let opts = extract_options(key, message, self.inner.scheme());
        json(&self.inner.extract_against(suspect.mesh(), &opts, &mut reporter(&progress)).map_err(js_err)?)
    }

    /// Reads a suspect given as arrays against this mesh as the original.
    #[wasm_bindgen(js_name = extractMesh)]
    pub fn extract_mesh(
        &mut self,
        positions: &[f64],
        indices: &[u32],
        key: &str,
        message: Option<String>,
        progress: Option<ProgressCallback>,
    ) -> Result<String, JsError> {
        let suspect = raw_mesh(positions, indices).map_err(js_err)?;
        let opts = extract_options(key, message, self.inner.scheme());
        json(&self.inner.extract_against(&suspect, &opts, &mut reporter(&progress)).map_err(js_err)?)
    }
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
    Ok(AttackOutput { bytes, report: json(&report)? })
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

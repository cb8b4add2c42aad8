//! [`PreparedModel`]: a mesh read and partitioned once, for many operations, with its patch bases
//! computable by workers.

use super::boundary::*;
use super::{FileOutput, MeshOutput};
use crate::pipeline;
use wasm_bindgen::prelude::*;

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
        bytes: Vec<u8>,
        name: &str,
        scheme: Option<String>,
        sibling_names: Option<String>,
        sibling_bytes: Option<Vec<u8>>,
        sibling_lengths: Option<Vec<u32>>,
    ) -> Result<PreparedModel, JsError> {
        let siblings = unpack_siblings(sibling_names, sibling_bytes, sibling_lengths).map_err(js_err)?;
        let scheme = scheme.filter(|s| !s.is_empty());
        // Taken, not borrowed: the document keeps these bytes instead of a copy of them.
        let inner = pipeline::Prepared::from_file_owned(name, bytes, &siblings, scheme.as_deref()).map_err(js_err)?;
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

    /// Drops the file and its raw mesh, keeping what reading suspects against it needs (about
    /// 1 GB less on a 10 M-vertex scan); marking it or reading it blind then fails.
    #[wasm_bindgen(js_name = releaseFile)]
    pub fn release_file(&mut self) {
        self.inner.release_file();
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
    ) -> Result<FileOutput, JsError> {
        let opts = embed_options(key, message, strength, self.inner.scheme());
        let main_name =
            output_name.filter(|n| !n.is_empty()).unwrap_or_else(|| pipeline::marked_name(self.inner.name()));
        let (files, report) = self.inner.embed_files(&opts, &main_name, &mut reporter(&progress)).map_err(js_err)?;
        let report = json(&report)?;
        let mut files = files.into_iter();
        let main = files.next().expect("the main file is always written");
        Ok(FileOutput { bytes: main.bytes, report, extra: files.map(|f| (f.name, f.bytes)).collect(), main_name })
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
        bytes: Vec<u8>,
        name: &str,
        key: &str,
        message: Option<String>,
        sibling_names: Option<String>,
        sibling_bytes: Option<Vec<u8>>,
        sibling_lengths: Option<Vec<u32>>,
        progress: Option<ProgressCallback>,
    ) -> Result<String, JsError> {
        let siblings = unpack_siblings(sibling_names, sibling_bytes, sibling_lengths).map_err(js_err)?;
        let suspect = crate::io::read_set_owned(name, bytes, &siblings).map_err(js_err)?;
        let opts = extract_options(key, message, self.inner.scheme());
        json(&self.inner.extract_against_file(&suspect, &opts, &mut reporter(&progress)).map_err(js_err)?)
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

//! The results handed to JS: [`FileOutput`] for every operation that returns files, [`MeshOutput`]
//! for a mesh marked as arrays. Bytes are moved out once, never copied twice across the boundary.

use wasm_bindgen::prelude::*;

/// A file operation's result (an embed's marked file(s), an attack's attacked file): the main
/// file, the files that follow it and the report.
#[wasm_bindgen]
pub struct FileOutput {
    pub(super) bytes: Vec<u8>,
    pub(super) report: String,
    /// Files after the main one (a `.gltf`'s rewritten buffers).
    pub(super) extra: Vec<(String, Vec<u8>)>,
    pub(super) main_name: String,
}

#[wasm_bindgen]
impl FileOutput {
    /// The main file's bytes (moved out; a second call returns an empty array).
    #[wasm_bindgen(js_name = takeBytes)]
    pub fn take_bytes(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.bytes)
    }

    /// The report as JSON (`pipeline::EmbedReport` or `attack::file::AttackReport`).
    #[wasm_bindgen(getter)]
    pub fn report(&self) -> String {
        self.report.clone()
    }

    /// The main output file's name (an embed's `outputName`, or `<stem>.marked.<ext>`; an attack's
    /// `outName`, or the input's name).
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

/// Result of marking a mesh given as arrays: its new positions and the report.
#[wasm_bindgen]
pub struct MeshOutput {
    pub(super) positions: Vec<f64>,
    pub(super) report: String,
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

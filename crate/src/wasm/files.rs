//! One-call operations on files: embed into a file, extract from a file (blind or against the
//! original). Each prepares the mesh and runs one operation of [`PreparedModel`].

use super::boundary::ProgressCallback;
use super::{FileOutput, PreparedModel};
use crate::pipeline;
use wasm_bindgen::prelude::*;

/// Embeds a mark into a mesh file. `strength` NaN or undefined and `scheme` empty pick defaults.
/// Optional trailing arguments: the files a `.gltf` refers to (`sibling_names` a JSON array,
/// `sibling_bytes` their contents concatenated, `sibling_lengths` each length), the main
/// output's name, which names rewritten buffers (`<stem>.bin`), and a progress callback.
#[wasm_bindgen(js_name = embedFile)]
#[allow(clippy::too_many_arguments)]
pub fn embed_file(
    bytes: Vec<u8>,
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
) -> Result<FileOutput, JsError> {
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
    bytes: Vec<u8>,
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
                obytes,
                &oname,
                scheme,
                original_sibling_names,
                original_sibling_bytes,
                original_sibling_lengths,
            )?;
            // Only the original's mesh is needed from here: its file goes before the suspect is
            // read (on a big scan, a gigabyte of the 4 GB).
            original.release_file();
            original.extract_file(bytes, name, key, message, sibling_names, sibling_bytes, sibling_lengths, progress)
        }
        None => PreparedModel::from_file(bytes, name, scheme, sibling_names, sibling_bytes, sibling_lengths)?
            .extract_blind(key, message, progress),
    }
}

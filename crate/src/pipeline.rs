//! File-level operations shared by every front: read a file, weld, run a scheme, measure, write
//! the file back in its own format. The wasm bindings and the native bench call only this.

use crate::error::{MeshmarkError, Result};
use crate::formats;
use crate::key::Key;
use crate::mesh::WeldedMesh;
use crate::payload::{self, PAYLOAD_BITS};
use serde::Serialize;

/// What to embed and how.
#[derive(Debug, Clone, Default)]
pub struct EmbedOptions {
    /// Secret passphrase.
    pub key: String,
    /// Message: `hex:` + 16 hex digits, or up to 8 UTF-8 bytes of text.
    pub message: String,
    /// Scheme strength; `None` picks the scheme's default.
    pub strength: Option<f64>,
    /// Scheme name; `None` picks the default scheme.
    pub scheme: Option<String>,
}

/// What an embed did, with the names the CLI's JSON uses.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct EmbedReport {
    /// Scheme used.
    pub scheme: String,
    /// Strength used.
    pub strength: f64,
    /// Carriers used.
    pub capacity: usize,
    /// Patches the mesh was split into.
    pub patches: usize,
    /// Vertices in the file.
    pub vertices: usize,
    /// Vertices after welding, the ones the computation sees.
    pub welded_vertices: usize,
    /// Triangles after welding.
    pub faces: usize,
    /// The 64-bit payload embedded, 16 lowercase hex digits.
    pub payload: String,
    /// Root mean square vertex displacement, % of the bounding-box diagonal.
    pub mrms_percent: f64,
    /// Symmetric Hausdorff distance between input and output surfaces, % of the diagonal.
    pub hausdorff_percent: f64,
    /// Largest vertex displacement, % of the diagonal.
    pub max_displacement_percent: f64,
    /// File format of input and output.
    pub format: String,
}

/// How to extract.
#[derive(Debug, Clone, Default)]
pub struct ExtractOptions {
    /// Secret passphrase.
    pub key: String,
    /// The original, unmarked file (name, bytes) for informed extraction.
    pub original: Option<(String, Vec<u8>)>,
    /// The message expected, to count bit errors.
    pub message: Option<String>,
    /// Scheme name; `None` picks the default scheme.
    pub scheme: Option<String>,
}

/// What an extraction found, with the names the CLI's JSON uses.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct ExtractReport {
    /// The payload read, 16 lowercase hex digits.
    pub payload: String,
    /// The payload as text, when it is text.
    pub message: Option<String>,
    /// Whether the mark is present under this key.
    pub detected: bool,
    /// Chance that an unmarked mesh or a wrong key scores at least as high.
    pub p_value: f64,
    /// Bits that differ from `--message`, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bit_errors: Option<u32>,
    /// Chance of at least this many matching bits by luck, when a message is given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message_p_value: Option<f64>,
    /// "blind" (suspect alone) or "informed" (against the original).
    pub evidence: String,
    /// Scheme used.
    pub scheme: String,
    /// Carriers that voted.
    pub carriers: usize,
    /// Payload bits that got no vote at all.
    pub erased_bits: usize,
}

/// Name of the default scheme.
pub const DEFAULT_SCHEME: &str = "classic";

/// Reads and welds a file.
pub fn load(name: &str, bytes: &[u8]) -> Result<(formats::Document, WeldedMesh)> {
    let doc = formats::read(name, bytes)?;
    let welded = WeldedMesh::weld(doc.mesh())?;
    Ok((doc, welded))
}

/// Embeds a mark in a file; returns the new file's bytes (same format) and a report.
pub fn embed_file(name: &str, bytes: &[u8], opts: &EmbedOptions) -> Result<(Vec<u8>, EmbedReport)> {
    let _ = (
        name,
        bytes,
        opts,
        Key::from_passphrase(""),
        payload::parse_message,
        PAYLOAD_BITS,
    );
    Err(MeshmarkError::InvalidArgument(
        "embed not implemented yet".into(),
    ))
}

/// Reads a mark from a suspect file, optionally against the original.
pub fn extract_file(name: &str, bytes: &[u8], opts: &ExtractOptions) -> Result<ExtractReport> {
    let _ = (name, bytes, opts);
    Err(MeshmarkError::InvalidArgument(
        "extract not implemented yet".into(),
    ))
}

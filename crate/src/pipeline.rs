//! File-level operations shared by every front: read a file, weld, run a scheme, measure, write
//! the file back in its own format. The wasm bindings and the native bench call only this.

use crate::error::{MeshmarkError, Result};
use crate::formats;
use crate::key::Key;
use crate::mesh::WeldedMesh;
use crate::model::{Model, DEFAULT_PATCH_SIZE};
use crate::payload::{self, PAYLOAD_BITS};
use crate::{classic, correspond, metrics};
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

/// Checks the scheme name and returns it.
fn scheme_name(scheme: &Option<String>) -> Result<&str> {
    let name = scheme.as_deref().unwrap_or(DEFAULT_SCHEME);
    match name {
        "classic" => Ok(name),
        other => Err(MeshmarkError::InvalidArgument(format!(
            "unknown scheme '{other}'; available: classic"
        ))),
    }
}

/// Embeds a mark in a file; returns the new file's bytes (same format) and a report.
pub fn embed_file(name: &str, bytes: &[u8], opts: &EmbedOptions) -> Result<(Vec<u8>, EmbedReport)> {
    let scheme = scheme_name(&opts.scheme)?;
    let payload = payload::parse_message(&opts.message)?;
    let (doc, welded) = load(name, bytes)?;
    let key = Key::from_passphrase(&opts.key);
    let model = Model::new(welded, DEFAULT_PATCH_SIZE)?;
    let strength = match opts.strength {
        Some(s) => s,
        None => classic::default_strength(&model)?,
    };
    let marked = classic::embed(&model, &key, payload, strength)?;
    let mesh = &model.mesh;
    let d = metrics::distortion(
        &mesh.positions,
        &marked.positions,
        &mesh.triangles,
        mesh.bbox_diagonal(),
    );
    let out = doc.write(&mesh.unweld(&doc.mesh().positions, &marked.positions))?;
    let report = EmbedReport {
        scheme: scheme.to_string(),
        strength,
        capacity: marked.capacity,
        patches: model.bases.len(),
        vertices: doc.mesh().positions.len(),
        welded_vertices: mesh.vertex_count(),
        faces: mesh.triangles.len(),
        payload: payload::payload_hex(payload),
        mrms_percent: d.mrms_percent,
        hausdorff_percent: d.hausdorff_percent,
        max_displacement_percent: d.max_displacement_percent,
        format: doc.kind().name().to_string(),
    };
    Ok((out, report))
}

/// Reads a mark from a suspect file, optionally against the original.
pub fn extract_file(name: &str, bytes: &[u8], opts: &ExtractOptions) -> Result<ExtractReport> {
    let scheme = scheme_name(&opts.scheme)?;
    let expected = opts
        .message
        .as_deref()
        .map(payload::parse_message)
        .transpose()?;
    let (_, suspect) = load(name, bytes)?;
    let key = Key::from_passphrase(&opts.key);
    let (read, evidence) = match &opts.original {
        Some((oname, obytes)) => {
            let (_, original) = load(oname, obytes)?;
            let model = Model::new(original, DEFAULT_PATCH_SIZE)?;
            let mapped = correspond::nearest_vertices(&model.mesh.positions, &suspect.positions);
            (
                classic::extract(&model, &mapped, &key, true, None),
                "informed",
            )
        }
        None => {
            let model = Model::new(suspect, DEFAULT_PATCH_SIZE)?;
            let positions = model.mesh.positions.clone();
            (
                classic::extract(&model, &positions, &key, false, None),
                "blind",
            )
        }
    };
    let (bits, erased) = read.tally.decide();
    let value = payload::from_bits(&bits);
    let bit_errors = expected.map(|m| (m ^ value).count_ones());
    let message_p_value = bit_errors
        .map(|e| payload::binomial_tail_half(PAYLOAD_BITS as u64, PAYLOAD_BITS as u64 - e as u64));
    Ok(ExtractReport {
        payload: payload::payload_hex(value),
        message: payload::payload_text(value),
        detected: read.p_value < payload::DETECTION_P,
        p_value: read.p_value,
        bit_errors,
        message_p_value,
        evidence: evidence.to_string(),
        scheme: scheme.to_string(),
        carriers: read.tally.total() as usize,
        erased_bits: erased,
    })
}

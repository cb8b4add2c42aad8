//! What the pipeline answers: the embed and extraction reports, with the field names the CLI's
//! JSON and the library's objects use.

use serde::Serialize;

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
    /// Things the user should know about the output (e.g. quantized positions weakening the mark).
    pub warnings: Vec<String>,
    /// For quantized glTF positions (`KHR_mesh_quantization`): the mark read back from the
    /// written file, so the rounding's effect is measured, not guessed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub quantization: Option<QuantizationCheck>,
}

/// What re-reading a quantized output found.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct QuantizationCheck {
    /// Bits per stored coordinate (the smallest over the POSITION accessors).
    pub bits: u32,
    /// Payload bits read wrong from the written file alone.
    pub blind_bit_errors: u32,
    /// Payload bits read wrong from the written file against the input.
    pub informed_bit_errors: u32,
    /// Whether the informed reading still detects the mark.
    pub informed_detected: bool,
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
    /// Bits with no surviving carrier: payload bits (classic, robust blind) or coded bits of the
    /// informed layer's 210-bit codeword (robust informed).
    pub erased_bits: usize,
    /// `log10` of `pValue`, which stays meaningful where `pValue` itself underflows.
    pub log10_p_value: f64,
    /// Informed: RMS distance of the registered suspect to the original, % of the diagonal.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub registration_rms_percent: Option<f64>,
    /// Informed: share of the suspect that overlaps the original after registration.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overlap: Option<f64>,
    /// Informed: original vertices with no suspect surface near them.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub erased_vertices: Option<usize>,
}

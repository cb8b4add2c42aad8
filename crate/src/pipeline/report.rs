//! What the pipeline answers: the embed and extraction reports, with the field names the CLI's
//! JSON and the library's objects use.

use crate::numeric::similarity::Similarity;
use crate::schemes::code::CODED_BITS;
use crate::schemes::payload::PAYLOAD_BITS;
use crate::schemes::trace::Evidence;
use serde::{Deserialize, Serialize};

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
    /// When a message is given: a bound on the chance that a file without this key's mark of
    /// that message (unmarked, or marked under another key) scores as high against its codeword.
    /// A candidate test on the soft evidence, so it holds where the 64 bits cannot be decoded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message_p_value: Option<f64>,
    /// When a message is given: whether its mark is present (`messagePValue` at most the
    /// detection level). `detected` is then true too, even if the payload read is not it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message_found: Option<bool>,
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
    /// Informed: share of the original's vertices the suspect covers (`1 − erasedVertices / n`):
    /// how much of the original was found, where `overlap` is how much of the suspect (or of the
    /// part or piece read) the original explains.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub original_found: Option<f64>,
    /// Informed: the similarity registration found, taking suspect coordinates onto the
    /// original's (what a viewer draws the two superimposed with).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transform: Option<TransformReport>,
    /// The robust scheme's soft evidence, for testing candidates (recipients) against it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub soft: Option<SoftReport>,
    /// Where in a bigger suspect the mark was found, when it was not the whole file: a named part
    /// (OBJ object or group, glTF mesh) or a connected piece ("connected piece around (x, y, z)").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// The other places of the suspect the mark was found in, each apart from `part` and from
    /// one another (several copies of the model, or several marked models, in one file).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub copies: Vec<CopyReport>,
}

/// Another place of a suspect the mark was found in (see [`ExtractReport::copies`]).
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct CopyReport {
    /// The part or piece, named as [`ExtractReport::part`] names one.
    pub part: String,
    /// The payload read there, 16 lowercase hex digits.
    pub payload: String,
    /// That payload as text, when it is text.
    pub message: Option<String>,
    /// Its p-value, paid for the readings of its kind as the reported one's is.
    pub p_value: f64,
    /// `log10` of `pValue`.
    pub log10_p_value: f64,
    /// Bits that differ from `--message`, when given.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bit_errors: Option<u32>,
    /// When a message is given: whether its mark is there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub message_found: Option<bool>,
    /// Informed: the similarity taking that place onto the original.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transform: Option<TransformReport>,
}

impl From<&ExtractReport> for CopyReport {
    fn from(r: &ExtractReport) -> CopyReport {
        CopyReport {
            part: r.part.clone().unwrap_or_default(),
            payload: r.payload.clone(),
            message: r.message.clone(),
            p_value: r.p_value,
            log10_p_value: r.log10_p_value,
            bit_errors: r.bit_errors,
            message_found: r.message_found,
            transform: r.transform.clone(),
        }
    }
}

/// The soft evidence of a robust read: one value per transmitted bit, positive where it reads 1
/// (see [`crate::schemes::trace::Evidence`]).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SoftReport {
    /// "informed" (the codeword's coded bits) or "blind" (the 64 payload bits).
    pub layer: String,
    /// The soft values.
    pub values: Vec<f64>,
    /// Blind: the prior weight of the reading's quantizer level and unsmoothing (see
    /// `BlindRead::prior_weight`); 1 for informed evidence.
    pub weight: f64,
    /// Blind: the soft values at the default reading too, when the decoder chose another one
    /// (tracing tests recipients at both and pays a factor of 2); empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub alternate: Vec<f64>,
    /// How many readings the read chose this one among, and tracing pays that factor: 2 where
    /// the legacy structure was read as well (see [`read_prepared`](super::read_prepared)), 2
    /// where an informed suspect was also read at its kept vertices alone, 4 where both; 1
    /// (left out of the JSON) otherwise.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub structures: usize,
}

fn one() -> usize {
    1
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

impl SoftReport {
    /// Every reading's evidence, checked: the chosen one first, then the default reading's
    /// when it is another.
    pub fn readings(&self) -> crate::error::Result<Vec<Evidence>> {
        let mut out = vec![self.evidence()?];
        if !self.alternate.is_empty() {
            let alt = SoftReport { values: self.alternate.clone(), alternate: Vec::new(), ..self.clone() };
            out.push(alt.evidence()?);
        }
        Ok(out)
    }

    /// The evidence, checked: as many values as the layer sends bits, all finite.
    pub fn evidence(&self) -> crate::error::Result<Evidence> {
        let bad = |m: String| crate::error::MeshmarkError::InvalidArgument(format!("soft evidence: {m}"));
        if self.values.iter().any(|v| !v.is_finite()) {
            return Err(bad("a value is not finite".into()));
        }
        match (self.layer.as_str(), self.values.len()) {
            ("informed", n) if n == CODED_BITS => Ok(Evidence::Coded(self.values.clone())),
            ("blind", n) if n == PAYLOAD_BITS => Ok(Evidence::Uncoded(self.values.clone())),
            (layer, n) => Err(bad(format!("{n} values for layer '{layer}'"))),
        }
    }
}

/// A similarity `x ↦ scale · rotation · x + translation`, in the forms a caller needs: the parts,
/// and the 4×4 matrix in column-major order (as three.js `Matrix4.fromArray` and glTF take it).
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct TransformReport {
    /// Uniform scale factor.
    pub scale: f64,
    /// Rotation matrix, row-major.
    pub rotation: [f64; 9],
    /// Translation.
    pub translation: [f64; 3],
    /// `scale · rotation` and `translation` as a 4×4 matrix, column-major.
    pub matrix: [f64; 16],
}

impl From<&Similarity> for TransformReport {
    fn from(t: &Similarity) -> TransformReport {
        let r = t.rotation;
        let mut matrix = [0.0; 16];
        for col in 0..3 {
            for row in 0..3 {
                matrix[col * 4 + row] = t.scale * r[row][col];
            }
            matrix[12 + col] = t.translation[col];
        }
        matrix[15] = 1.0;
        TransformReport {
            scale: t.scale,
            rotation: [r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]],
            translation: t.translation,
            matrix,
        }
    }
}

//! Extraction: a suspect (file or mesh) read blind or against the original, in two steps so a
//! batch can share the first: the key-independent preparation (weld and decompose, or register
//! and resample) and the keyed read that becomes the report.

use super::admit::{admit, model_for, scheme_name};
use super::{ExtractOptions, ExtractReport};
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::schemes::classic;
use crate::schemes::key::Key;
use crate::schemes::payload::{self, PAYLOAD_BITS};
use crate::schemes::robust::{self, blind};
use crate::spectral::Model;
use crate::verify::{correspond, resample};

/// What a scheme's reader found, before it becomes a report.
struct Reading {
    payload: u64,
    ln_p: f64,
    ln_p_message: Option<f64>,
    carriers: usize,
    erased_bits: usize,
    evidence: &'static str,
}

/// Reads a mark from a suspect file, optionally against the original (`opts.original`).
pub fn extract_file(name: &str, bytes: &[u8], opts: &ExtractOptions) -> Result<ExtractReport> {
    extract_files(name, bytes, &[], &[], opts)
}

/// [`extract_file`] for files with siblings: `siblings` are the suspect's referenced files,
/// `original_siblings` those of `opts.original`.
pub fn extract_files(
    name: &str,
    bytes: &[u8],
    siblings: &[(String, Vec<u8>)],
    original_siblings: &[(String, Vec<u8>)],
    opts: &ExtractOptions,
) -> Result<ExtractReport> {
    let suspect = io::read_set(name, bytes, siblings)?;
    let original = match &opts.original {
        Some((oname, obytes)) => Some(io::read_set(oname, obytes, original_siblings)?),
        None => None,
    };
    extract_mesh(suspect.mesh(), original.as_ref().map(|d| d.mesh()), opts)
}

/// Reads a mark from a suspect mesh, optionally against the original mesh (`opts.original` is
/// not read here: the caller passes the mesh).
pub fn extract_mesh(suspect: &RawMesh, original: Option<&RawMesh>, opts: &ExtractOptions) -> Result<ExtractReport> {
    let scheme = scheme_name(opts.scheme.as_deref())?;
    let original = match original {
        Some(raw) => Some(prepare_original(raw, Some(scheme))?),
        None => None,
    };
    extract_prepared(suspect, original.as_ref(), opts)
}

/// The original prepared once for many informed extractions with `scheme` (batch verification,
/// benchmarks): its welded mesh, patches and bases.
pub fn prepare_original(raw: &RawMesh, scheme: Option<&str>) -> Result<Model> {
    model_for(scheme_name(scheme)?, WeldedMesh::weld(raw)?)
}

/// [`extract_mesh`] with the original already prepared by [`prepare_original`] for the same scheme.
pub fn extract_prepared(suspect: &RawMesh, original: Option<&Model>, opts: &ExtractOptions) -> Result<ExtractReport> {
    let prepared = prepare_suspect(suspect, original, opts.scheme.as_deref())?;
    read_prepared(&prepared, original, opts)
}

/// A suspect with everything that does not depend on the key done: welded and decomposed (blind)
/// or registered and resampled onto the original (informed). [`read_prepared`] then reads it
/// under any number of keys, as the false-positive measurement does.
pub struct PreparedSuspect {
    pub(super) scheme: &'static str,
    pub(super) evidence: SuspectEvidence,
}

pub(super) enum SuspectEvidence {
    /// The suspect's own model, for a blind read.
    Blind(Box<Model>),
    /// Classic informed: the suspect's vertex nearest each original vertex.
    Corresponded(Vec<[f64; 3]>),
    /// Robust informed: positions resampled onto the original's vertices, which ones were found,
    /// and the registration's residual (% of diagonal), overlap and erased vertices.
    Resampled { positions: Vec<[f64; 3]>, found: Vec<bool>, registration: (f64, f64, usize) },
}

/// Does the key-independent part of an extraction (see [`PreparedSuspect`]).
pub fn prepare_suspect(suspect: &RawMesh, original: Option<&Model>, scheme: Option<&str>) -> Result<PreparedSuspect> {
    prepare_suspect_against(suspect, original.map(|m| &m.mesh), scheme_name(scheme)?)
}

/// [`prepare_suspect`] against the original's welded mesh alone (its bases are not needed).
pub(super) fn prepare_suspect_against(
    suspect: &RawMesh,
    original: Option<&WeldedMesh>,
    scheme: &'static str,
) -> Result<PreparedSuspect> {
    let suspect = WeldedMesh::weld(suspect)?;
    let evidence = match (scheme, original) {
        ("classic", Some(mesh)) => {
            SuspectEvidence::Corresponded(correspond::nearest_vertices(&mesh.positions, &suspect.positions))
        }
        (_, Some(mesh)) => {
            admit(scheme, suspect.vertex_count())?;
            let suspect_raw = RawMesh { positions: suspect.positions, triangles: suspect.triangles };
            let (reg, resampled) =
                resample::register_and_resample(mesh, &suspect_raw, &resample::ResampleOptions::default())?;
            SuspectEvidence::Resampled {
                positions: resampled.positions,
                found: resampled.found,
                registration: (reg.rms_percent, reg.overlap, resampled.erasures),
            }
        }
        (_, None) => SuspectEvidence::Blind(Box::new(model_for(scheme, suspect)?)),
    };
    Ok(PreparedSuspect { scheme, evidence })
}

/// Reads a prepared suspect under `opts.key` (and `opts.message`); `original` must be the model
/// the suspect was prepared against, if any. `opts.original` and `opts.scheme` are not used.
pub fn read_prepared(
    prepared: &PreparedSuspect,
    original: Option<&Model>,
    opts: &ExtractOptions,
) -> Result<ExtractReport> {
    let expected = opts.message.as_deref().map(payload::parse_message).transpose()?;
    let key = Key::from_passphrase(&opts.key);
    let mut registration = None;
    let r = match (&prepared.evidence, original) {
        (SuspectEvidence::Corresponded(mapped), Some(model)) => {
            classic_reading(classic::extract(model, mapped, &key, true, None), expected, "informed")
        }
        (SuspectEvidence::Resampled { positions, found, registration: reg }, Some(model)) => {
            registration = Some(*reg);
            let soft = robust::informed::read(model, &key, positions, found);
            Reading {
                payload: soft.payload(),
                ln_p: soft.ln_p_value(),
                ln_p_message: expected.map(|m| soft.ln_p_value_for(m)),
                carriers: soft.carriers,
                erased_bits: soft.erased_bits,
                evidence: "informed",
            }
        }
        (SuspectEvidence::Blind(model), _) if prepared.scheme == "classic" => {
            let positions = model.mesh.positions.clone();
            classic_reading(classic::extract(model, &positions, &key, false, None), expected, "blind")
        }
        (SuspectEvidence::Blind(model), _) => {
            let (read, _level, ln_p) = blind::read(model, &key, &model.mesh.positions);
            Reading {
                payload: read.payload,
                ln_p,
                ln_p_message: expected.map(|m| match_ln_p(m, read.payload)),
                carriers: read.features,
                erased_bits: 0,
                evidence: "blind",
            }
        }
        (_, None) => {
            return Err(MeshmarkError::InvalidArgument(
                "this suspect was prepared against an original; pass the same original to read it".into(),
            ))
        }
    };
    let bit_errors = expected.map(|m| (m ^ r.payload).count_ones());
    let p_value = r.ln_p.exp().max(f64::MIN_POSITIVE);
    Ok(ExtractReport {
        payload: payload::payload_hex(r.payload),
        message: payload::payload_text(r.payload),
        detected: r.ln_p < payload::DETECTION_P.ln(),
        p_value,
        bit_errors,
        message_p_value: r.ln_p_message.map(|l| l.exp().max(f64::MIN_POSITIVE)),
        evidence: r.evidence.to_string(),
        scheme: prepared.scheme.to_string(),
        carriers: r.carriers,
        erased_bits: r.erased_bits,
        log10_p_value: r.ln_p / std::f64::consts::LN_10,
        registration_rms_percent: registration.map(|r| r.0),
        overlap: registration.map(|r| r.1),
        erased_vertices: registration.map(|r| r.2),
    })
}

/// `ln P(at least this many of 64 fair coin bits match the message)`.
fn match_ln_p(message: u64, read: u64) -> f64 {
    let matches = PAYLOAD_BITS as u64 - (message ^ read).count_ones() as u64;
    payload::binomial_tail_half(PAYLOAD_BITS as u64, matches).max(f64::MIN_POSITIVE).ln()
}

fn classic_reading(read: classic::ClassicRead, expected: Option<u64>, evidence: &'static str) -> Reading {
    let (bits, erased) = read.tally.decide();
    let value = payload::from_bits(&bits);
    Reading {
        payload: value,
        ln_p: read.p_value.max(f64::MIN_POSITIVE).ln(),
        ln_p_message: expected.map(|m| match_ln_p(m, value)),
        carriers: read.tally.total() as usize,
        erased_bits: erased,
        evidence,
    }
}

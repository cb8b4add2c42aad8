//! Extraction: a suspect (file or mesh) read blind or against the original, in two steps so a
//! batch can share the first: the key-independent preparation (weld and decompose, or register
//! and resample) and the keyed read that becomes the report.

use super::admit::{admit, model_for, scheme_name};
use super::{ExtractOptions, ExtractReport, SoftReport, TransformReport};
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::numeric::similarity::Similarity;
use crate::schemes::classic;
use crate::schemes::key::Key;
use crate::schemes::payload::{self, PAYLOAD_BITS};
use crate::schemes::robust::{self, blind};
use crate::schemes::trace::Evidence;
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
    soft: Option<SoftReport>,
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
    let scheme = scheme_name(opts.scheme.as_deref())?;
    let original = match original {
        Some(doc) => Some(prepare_original(doc.mesh(), Some(scheme))?),
        None => None,
    };
    let whole = extract_prepared(suspect.mesh(), original.as_ref(), opts)?;
    best_of_parts(whole, suspect.mesh(), suspect.parts(), opts, |part| extract_prepared(part, original.as_ref(), opts))
}

/// A read of a file with named parts (OBJ objects and groups, glTF meshes): each part is read on
/// its own (by `read`) as well as the whole (`whole`, its report), since a marked model packed
/// beside others in one file keeps its own patches only when read alone, and registers onto the
/// original only without the others. The most significant reading is reported, with the part it
/// came from, and its p-values pay for the readings tried (a union bound).
pub fn best_of_parts(
    whole: ExtractReport,
    raw: &RawMesh,
    parts: &[io::Part],
    opts: &ExtractOptions,
    mut read: impl FnMut(&RawMesh) -> Result<ExtractReport>,
) -> Result<ExtractReport> {
    if parts.is_empty() {
        return Ok(whole);
    }
    let mut readings = vec![whole];
    for part in parts {
        let triangles: Vec<[u32; 3]> =
            part.triangles.iter().flat_map(|r| raw.triangles[r.clone()].iter().copied()).collect();
        let sub = RawMesh::compact(&raw.positions, &triangles);
        // A part too small or too flat for the scheme carries no mark of its own.
        if let Ok(mut r) = read(&sub) {
            r.part = Some(part.name.clone());
            readings.push(r);
        }
    }
    let n = readings.len() as f64;
    let ln_n = n.ln();
    let strength = |r: &ExtractReport| {
        let message = r.message_p_value.map_or(0.0, |p| p.ln());
        (r.log10_p_value * std::f64::consts::LN_10).min(message)
    };
    let best =
        (0..readings.len()).min_by(|&a, &b| strength(&readings[a]).total_cmp(&strength(&readings[b]))).unwrap_or(0);
    let mut r = readings.swap_remove(best);
    let ln_p = (r.log10_p_value * std::f64::consts::LN_10 + ln_n).min(0.0);
    r.log10_p_value = ln_p / std::f64::consts::LN_10;
    r.p_value = ln_p.exp().max(f64::MIN_POSITIVE);
    r.message_p_value = r.message_p_value.map(|p| (p * n).clamp(f64::MIN_POSITIVE, 1.0));
    let expected = opts.message.as_deref().map(payload::parse_message).transpose()?;
    let read = u64::from_str_radix(&r.payload, 16).unwrap_or(0);
    (r.detected, r.message_found) = verdict(ln_p, r.message_p_value.map(f64::ln), expected, read);
    // A part is named only where a mark was found in it: the best of several unmarked parts
    // is not a place.
    if !r.detected {
        r.part = None;
    }
    Ok(r)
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
    /// the registration's residual (% of diagonal), overlap and erased vertices, and the
    /// similarity it found.
    Resampled { positions: Vec<[f64; 3]>, found: Vec<bool>, registration: (f64, f64, usize, Similarity) },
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
                registration: (reg.rms_percent, reg.overlap, resampled.erasures, reg.transform),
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
                soft: Some(SoftReport {
                    layer: "informed".into(),
                    values: soft.normalized(),
                    weight: 1.0,
                    alternate: Vec::new(),
                }),
            }
        }
        (SuspectEvidence::Blind(model), _) if prepared.scheme == "classic" => {
            let positions = model.mesh.positions.clone();
            classic_reading(classic::extract(model, &positions, &key, false, None), expected, "blind")
        }
        (SuspectEvidence::Blind(model), _) => {
            let (read, _level, ln_p) = blind::read(model, &key, &model.mesh.positions);
            let values = read.soft();
            // The candidate is tested at the reading the decoder chose, which was picked among
            // several: the bound pays that choice's prior weight.
            let candidate =
                |m: u64| (Evidence::Uncoded(values.clone()).ln_p_unmarked(m) - read.prior_weight.ln()).min(0.0);
            Reading {
                payload: read.payload,
                ln_p,
                ln_p_message: expected.map(candidate),
                carriers: read.features,
                erased_bits: 0,
                evidence: "blind",
                soft: Some(SoftReport {
                    layer: "blind".into(),
                    alternate: if read.default_soft == values { Vec::new() } else { read.default_soft.clone() },
                    values,
                    weight: read.prior_weight,
                }),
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
    let (detected, message_found) = verdict(r.ln_p, r.ln_p_message, expected, r.payload);
    Ok(ExtractReport {
        payload: payload::payload_hex(r.payload),
        message: payload::payload_text(r.payload),
        detected,
        p_value,
        bit_errors,
        message_p_value: r.ln_p_message.map(|l| l.exp().max(f64::MIN_POSITIVE)),
        message_found,
        evidence: r.evidence.to_string(),
        scheme: prepared.scheme.to_string(),
        carriers: r.carriers,
        erased_bits: r.erased_bits,
        log10_p_value: r.ln_p / std::f64::consts::LN_10,
        registration_rms_percent: registration.map(|r| r.0),
        overlap: registration.map(|r| r.1),
        erased_vertices: registration.map(|r| r.2),
        transform: registration.map(|r| TransformReport::from(&r.3)),
        soft: r.soft,
        part: None,
    })
}

/// `detected` and `messageFound` from a reading's `ln` p-value and its message's candidate bound:
/// the message's test passes at the detection level, unless the read itself decoded, with
/// conviction, a different payload (`read`): then the file carries another mark under this key
/// (a near message, such as another buyer's, would score well too).
fn verdict(ln_p: f64, ln_p_message: Option<f64>, expected: Option<u64>, read: u64) -> (bool, Option<bool>) {
    let level = payload::DETECTION_P.ln();
    let decoded = ln_p < level;
    let message_found = ln_p_message.map(|l| l < level && !(decoded && expected != Some(read)));
    (decoded || message_found == Some(true), message_found)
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
        soft: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_informed_report_carries_the_transform_that_takes_the_suspect_home() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let original = io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let (c, s) = (0.6_f64.cos(), 0.6_f64.sin());
        let moved: Vec<[f64; 3]> = original
            .positions
            .iter()
            .map(|p| [2.0 * (c * p[0] - s * p[1]) + 5.0, 2.0 * (s * p[0] + c * p[1]) - 1.0, 2.0 * p[2] + 0.5])
            .collect();
        let suspect = RawMesh { positions: moved.clone(), triangles: original.triangles.clone() };
        let opts = ExtractOptions { key: "k".into(), ..Default::default() };
        let report = extract_mesh(&suspect, Some(&original), &opts).unwrap();
        let m = report.transform.expect("an informed read reports its transform").matrix;
        let diag = WeldedMesh::weld(&original).unwrap().bbox_diagonal();
        for (q, p) in moved.iter().zip(&original.positions) {
            let back = [0, 1, 2].map(|r| m[r] * q[0] + m[4 + r] * q[1] + m[8 + r] * q[2] + m[12 + r]);
            let d = (0..3).map(|i| (back[i] - p[i]).powi(2)).sum::<f64>().sqrt();
            assert!(d < 1e-4 * diag, "vertex off by {d}");
        }
        assert!(extract_mesh(&suspect, None, &opts).unwrap().transform.is_none());
    }

    #[test]
    fn a_near_message_is_not_found_where_another_one_decodes() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let original = io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "buyer001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&original, &embed).unwrap();
        let marked = RawMesh { positions, triangles: original.triangles.clone() };
        let read = |m: &str| {
            let opts = ExtractOptions { key: "k".into(), message: Some(m.into()), ..Default::default() };
            extract_mesh(&marked, Some(&original), &opts).unwrap()
        };
        assert_eq!(read("buyer001").message_found, Some(true));
        // "buyer011" differs in one payload bit and scores high on this codeword, but the read
        // decodes buyer001 with conviction.
        let near = read("buyer011");
        assert_eq!(near.message_found, Some(false));
        assert_eq!(near.message.as_deref(), Some("buyer001"));
    }
}

#[cfg(test)]
mod part_tests {
    use super::*;

    fn obj_text(objects: &[(&str, &RawMesh)]) -> Vec<u8> {
        io::fresh::obj_objects(objects)
    }

    fn fixture(name: &str) -> RawMesh {
        let path = format!("{}/../tests/fixtures/meshes/{name}", env!("CARGO_MANIFEST_DIR"));
        io::read(name, &std::fs::read(path).unwrap()).unwrap().mesh().clone()
    }

    #[test]
    fn a_marked_object_beside_another_reads_blind_on_its_own() {
        let fandisk = fixture("fandisk.obj");
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "owner001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&fandisk, &embed).unwrap();
        let marked = RawMesh { positions, triangles: fandisk.triangles.clone() };
        // The other model sits apart, 3 times the size: together they make other patches.
        let cow = fixture("cow.obj");
        let other = RawMesh {
            positions: cow.positions.iter().map(|p| [3.0 * p[0] + 10.0, 3.0 * p[1], 3.0 * p[2]]).collect(),
            triangles: cow.triangles.clone(),
        };
        let scene = obj_text(&[("the other model", &other), ("marked", &marked)]);
        let opts = ExtractOptions { key: "k".into(), message: Some("owner001".into()), ..Default::default() };
        let doc = io::read("scene.obj", &scene).unwrap();
        assert_eq!(doc.parts().len(), 2);
        let report = extract_file("scene.obj", &scene, &opts).unwrap();
        assert!(report.detected);
        assert_eq!(report.bit_errors, Some(0));
        assert_eq!(report.part.as_deref(), Some("marked"));
        // Against the original, the marked part registers on its own.
        let original = obj_text(&[("original", &fandisk)]);
        let informed = ExtractOptions { original: Some(("fandisk.obj".into(), original)), ..opts.clone() };
        let report = extract_file("scene.obj", &scene, &informed).unwrap();
        assert_eq!((report.bit_errors, report.part.as_deref()), (Some(0), Some("marked")));
        assert!(report.registration_rms_percent.unwrap() < 0.1);
        // Unmarked, the same scene reports no mark.
        let clean = obj_text(&[("the other model", &other), ("unmarked", &fandisk)]);
        let report = extract_file("clean.obj", &clean, &opts).unwrap();
        assert!(!report.detected);
        assert_eq!(report.message_found, Some(false));
    }
}

//! Extraction: a suspect (file or mesh) read blind or against the original, in two steps so a
//! batch can share the first: the key-independent preparation (weld and decompose, or register
//! and resample) and the keyed read that becomes the report.

use super::admit::{admit, legacy_for, model_for, scheme_name, weld_for};
use super::{ExtractOptions, ExtractReport, SoftReport, TransformReport};
use crate::error::{MeshmarkError, Result};
use crate::mesh::{weld_or_reduce, RawMesh, Reduction, WeldedMesh};
use crate::numeric::similarity::Similarity;
use crate::schemes::classic;
use crate::schemes::key::Key;
use crate::schemes::payload::{self, PAYLOAD_BITS};
use crate::schemes::robust::{self, blind, blind::Search};
use crate::schemes::trace::Evidence;
use crate::spectral::Model;
use crate::verify::register::{Reference, RegisterOptions};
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

/// Whether a reading answers the question: a mark found, and the message asked for if any.
pub(super) fn settled(r: &ExtractReport) -> bool {
    r.detected && r.message_found != Some(false)
}

/// Whether a reading found the mark beyond doubt ([`DECISIVE_LOG10_P`]): no other candidate
/// could matter but as a copy to list.
pub(super) fn decisive(r: &ExtractReport) -> bool {
    settled(r) && r.log10_p_value < DECISIVE_LOG10_P
}

/// How significant a reading is: the smaller `ln` of its p-value and its message's bound.
pub(super) fn strength(r: &ExtractReport) -> f64 {
    let message = r.message_p_value.map_or(0.0, |p| p.ln());
    (r.log10_p_value * std::f64::consts::LN_10).min(message)
}

/// A reading with its p-values multiplied by `count / share` (the readings that share `share`
/// of the level) and its verdict taken again from them.
pub(super) fn adjusted(mut r: ExtractReport, count: usize, share: f64, expected: Option<u64>) -> ExtractReport {
    let factor = count as f64 / share;
    if factor == 1.0 {
        return r;
    }
    let ln_p = (r.log10_p_value * std::f64::consts::LN_10 + factor.ln()).min(0.0);
    r.log10_p_value = ln_p / std::f64::consts::LN_10;
    r.p_value = ln_p.exp().max(f64::MIN_POSITIVE);
    r.message_p_value = r.message_p_value.map(|p| (p * factor).clamp(f64::MIN_POSITIVE, 1.0));
    let read = u64::from_str_radix(&r.payload, 16).unwrap_or(0);
    (r.detected, r.message_found) = verdict(ln_p, r.message_p_value.map(f64::ln), expected, read);
    // A place is named only where a mark was found in it: the best of several unmarked places
    // is not a place.
    if !r.detected {
        r.part = None;
    }
    r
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
/// benchmarks): its welded mesh, patches and bases, and its legacy structure (decomposed when a
/// read first needs it).
pub fn prepare_original(raw: &RawMesh, scheme: Option<&str>) -> Result<Model> {
    let scheme = scheme_name(scheme)?;
    let welded = weld_for(scheme, raw)?;
    let legacy = legacy_for(scheme, raw, &welded);
    model_for(scheme, welded, legacy)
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
    /// Informed: the welded suspect, kept to be registered onto the original's legacy structure
    /// when the current one shows no mark.
    welded: Option<RawMesh>,
    /// That evidence, made the first time it is needed (`None`: it could not be).
    legacy: std::sync::OnceLock<Option<SuspectEvidence>>,
}

impl PreparedSuspect {
    pub(super) fn new(scheme: &'static str, evidence: SuspectEvidence, welded: Option<RawMesh>) -> PreparedSuspect {
        PreparedSuspect { scheme, evidence, welded, legacy: std::sync::OnceLock::new() }
    }

    /// Vertices of the mesh the evidence is held on (the suspect's, blind; the original's,
    /// informed).
    pub(super) fn vertices(&self) -> usize {
        match &self.evidence {
            SuspectEvidence::Blind(model) => model.mesh.vertex_count(),
            SuspectEvidence::Corresponded(positions) | SuspectEvidence::Resampled { positions, .. } => positions.len(),
        }
    }

    /// The evidence against `original`'s legacy structure (informed reads only).
    fn legacy_evidence(&self, original: &Model) -> Option<&SuspectEvidence> {
        let welded = self.welded.as_ref()?;
        self.legacy.get_or_init(|| evidence_against(self.scheme, welded, &original.mesh).ok()).as_ref()
    }
}

pub(super) enum SuspectEvidence {
    /// The suspect's own model, for a blind read.
    Blind(Box<Model>),
    /// Classic informed: the suspect's vertex nearest each original vertex.
    Corresponded(Vec<[f64; 3]>),
    /// Robust informed: positions resampled onto the original's vertices, which ones were found,
    /// the registration's residual (% of diagonal), overlap and erased vertices, and the
    /// similarity it found; and where the suspect keeps part of the original's vertices, the
    /// second reading at those alone ([`resample::Resampled::kept_alone`]).
    Resampled {
        positions: Vec<[f64; 3]>,
        found: Vec<bool>,
        registration: (f64, f64, usize, Similarity),
        kept_alone: Option<(Vec<[f64; 3]>, Vec<bool>)>,
    },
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
    if let (Some(mesh), Some(grid)) = (original, original.and_then(|m| m.reduction())) {
        return Ok(PreparedSuspect::new(scheme, through_grid(mesh, grid, suspect)?, None));
    }
    let welded = weld_for(scheme, suspect)?;
    Ok(match original {
        Some(mesh) => {
            let welded = RawMesh { positions: welded.positions, triangles: welded.triangles };
            PreparedSuspect::new(scheme, evidence_against(scheme, &welded, mesh)?, Some(welded))
        }
        None => {
            let legacy = legacy_for(scheme, suspect, &welded);
            PreparedSuspect::new(scheme, SuspectEvidence::Blind(Box::new(model_for(scheme, welded, legacy)?)), None)
        }
    })
}

/// The informed evidence of a welded suspect against the original's welded `mesh`.
fn evidence_against(scheme: &'static str, suspect: &RawMesh, mesh: &WeldedMesh) -> Result<SuspectEvidence> {
    Ok(match scheme {
        "classic" => SuspectEvidence::Corresponded(correspond::nearest_vertices(&mesh.positions, &suspect.positions)),
        _ => {
            admit(scheme, suspect.positions.len())?;
            let (reg, resampled) =
                resample::register_and_resample(mesh, suspect, &resample::ResampleOptions::default())?;
            SuspectEvidence::Resampled {
                positions: resampled.positions,
                found: resampled.found,
                registration: (reg.rms_percent, reg.overlap, resampled.erasures, reg.transform),
                kept_alone: resampled.kept_alone,
            }
        }
    })
}

/// A suspect seen by the proxy of a big original: registered onto the proxy (itself through its
/// own proxy when it is big too), then every one of its vertices moved into the original's frame
/// and averaged per cell of the original's grid ([`Reduction::cell_means`]). Averaging keeps what
/// the mark moved (it is smooth over a cell) and lowers what an attack adds per vertex.
fn through_grid(original: &WeldedMesh, grid: &Reduction, suspect: &RawMesh) -> Result<SuspectEvidence> {
    let small = weld_or_reduce(suspect)?;
    let small = RawMesh { positions: small.positions, triangles: small.triangles };
    let reference = Reference::new(&original.positions, &original.triangles)?;
    let reg = reference.register_mesh(&small, &RegisterOptions::default())?;
    drop(small);
    let (positions, found) =
        grid.cell_means(&original.positions, &suspect.positions, &suspect.triangles, |p| reg.transform.apply(p));
    let erased = found.iter().filter(|&&f| !f).count();
    Ok(SuspectEvidence::Resampled {
        positions,
        found,
        registration: (reg.rms_percent, reg.overlap, erased, reg.transform),
        kept_alone: None,
    })
}

/// `log10` of the p-value below which a reading under the current structure stands without the
/// legacy one. A mark made with the legacy structure can still be found through the current one
/// (its message's test passes at a few bit errors), but its legacy reading is far stronger
/// evidence (DamagedHelmet: 1e-2 against 1e-220), so a weaker reading does not stop the search.
pub const DECISIVE_LOG10_P: f64 = -20.0;

/// Reads a prepared suspect under `opts.key` (and `opts.message`); `original` must be the model
/// the suspect was prepared against, if any. `opts.original` and `opts.scheme` are not used.
///
/// Where the mesh read (blind, the suspect; informed, the original) has a legacy structure as
/// well, marks made before it changed are read with that one too unless the current one found
/// the mark decisively ([`DECISIVE_LOG10_P`]), the stronger reading is reported, and the
/// p-values pay for both (each is doubled, a union bound fixed before either is read).
pub fn read_prepared(
    prepared: &PreparedSuspect,
    original: Option<&Model>,
    opts: &ExtractOptions,
) -> Result<ExtractReport> {
    read_prepared_searching(prepared, original, opts, Search::Full)
}

/// [`read_prepared`] with a blind read's `search` chosen: [`Search::AsIs`] reads a blind
/// suspect through its current structure only (the legacy one, like the turned orders and the
/// smoothing walk, is a search for a copy the current reading missed), its p-values paying for
/// both structures as the full search's first reading does.
pub(super) fn read_prepared_searching(
    prepared: &PreparedSuspect,
    original: Option<&Model>,
    opts: &ExtractOptions,
    search: Search,
) -> Result<ExtractReport> {
    let expected = opts.message.as_deref().map(payload::parse_message).transpose()?;
    let scheme = prepared.scheme;
    let first = read_evidence(scheme, &prepared.evidence, original, opts, expected, search)?;
    let has_legacy = match (&prepared.evidence, original) {
        (SuspectEvidence::Blind(model), _) => model.has_legacy(),
        (_, Some(model)) => model.has_legacy() && prepared.welded.is_some(),
        (_, None) => false,
    };
    if !has_legacy {
        return Ok(first);
    }
    // Read as it is, the reading is still the first of the full search's two, and pays as it.
    let first = chosen_among_two(adjusted(first, 2, 1.0, expected));
    if decisive(&first) || search == Search::AsIs {
        return Ok(first);
    }
    let second = match (&prepared.evidence, original) {
        (SuspectEvidence::Blind(model), _) => {
            model.legacy().map(|legacy| read_blind(scheme, legacy, opts, expected, search))
        }
        (_, Some(model)) => model.legacy().and_then(|legacy| {
            let evidence = prepared.legacy_evidence(legacy)?;
            Some(read_evidence(scheme, evidence, Some(legacy), opts, expected, search))
        }),
        (_, None) => None,
    };
    Ok(match second {
        Some(Ok(r)) => {
            let second = chosen_among_two(adjusted(r, 2, 1.0, expected));
            if strength(&second) < strength(&first) {
                second
            } else {
                first
            }
        }
        _ => first,
    })
}

/// A reading of one of two structures: its soft evidence says so, for tracing to pay.
fn chosen_among_two(r: ExtractReport) -> ExtractReport {
    among_readings(r, 2)
}

/// A reading chosen among `count` (two structures, or two resamplings of one suspect): its soft
/// evidence says so, for tracing to pay, on top of any choice made before.
fn among_readings(mut r: ExtractReport, count: usize) -> ExtractReport {
    if let Some(soft) = r.soft.as_mut() {
        soft.structures = soft.structures.max(1) * count;
    }
    r
}

/// Reads one piece of evidence (see [`read_prepared`]).
fn read_evidence(
    scheme: &'static str,
    evidence: &SuspectEvidence,
    original: Option<&Model>,
    opts: &ExtractOptions,
    expected: Option<u64>,
    search: Search,
) -> Result<ExtractReport> {
    let key = Key::from_passphrase(&opts.key);
    let r = match (evidence, original) {
        (SuspectEvidence::Corresponded(mapped), Some(model)) => {
            classic_reading(classic::extract(model, mapped, &key, true, None), expected, "informed")
        }
        (SuspectEvidence::Resampled { positions, found, registration: reg, kept_alone }, Some(model)) => {
            let first = report_of(
                informed_reading(model, &key, positions, found, expected),
                scheme,
                Some(*reg),
                original,
                expected,
            );
            let Some((kept_positions, kept_found)) = kept_alone else {
                return Ok(first);
            };
            // Two readings of one suspect, fixed before either is read: each pays a factor of
            // 2, and tracing pays it too.
            let erased = kept_found.iter().filter(|&&f| !f).count();
            let second = report_of(
                informed_reading(model, &key, kept_positions, kept_found, expected),
                scheme,
                Some((reg.0, reg.1, erased, reg.3)),
                original,
                expected,
            );
            let [first, second] = [first, second].map(|r| among_readings(adjusted(r, 2, 1.0, expected), 2));
            return Ok(if strength(&second) < strength(&first) { second } else { first });
        }
        (SuspectEvidence::Blind(model), _) => return read_blind(scheme, model, opts, expected, search),
        (_, None) => {
            return Err(MeshmarkError::InvalidArgument(
                "this suspect was prepared against an original; pass the same original to read it".into(),
            ))
        }
    };
    Ok(report_of(r, scheme, None, original, expected))
}

/// The informed layer's reading of resampled `positions` (those not `found` erased).
fn informed_reading(
    model: &Model,
    key: &Key,
    positions: &[[f64; 3]],
    found: &[bool],
    expected: Option<u64>,
) -> Reading {
    let soft = robust::informed::read(model, key, positions, found);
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
            structures: 1,
        }),
    }
}

/// Reads a suspect's own `model` blind, searching as `search` says.
fn read_blind(
    scheme: &'static str,
    model: &Model,
    opts: &ExtractOptions,
    expected: Option<u64>,
    search: Search,
) -> Result<ExtractReport> {
    let key = Key::from_passphrase(&opts.key);
    let r = if scheme == "classic" {
        let positions = model.mesh.positions.clone();
        classic_reading(classic::extract(model, &positions, &key, false, None), expected, "blind")
    } else {
        let (read, _level, ln_p) = blind::read(model, &key, &model.mesh.positions, search);
        let values = read.soft();
        // The candidate is tested at the reading the decoder chose, which was picked among
        // several: the bound pays that choice's prior weight.
        let candidate = |m: u64| (Evidence::Uncoded(values.clone()).ln_p_unmarked(m) - read.prior_weight.ln()).min(0.0);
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
                structures: 1,
            }),
        }
    };
    Ok(report_of(r, scheme, None, None, expected))
}

/// The report of a reading.
fn report_of(
    r: Reading,
    scheme: &'static str,
    registration: Option<(f64, f64, usize, Similarity)>,
    original: Option<&Model>,
    expected: Option<u64>,
) -> ExtractReport {
    let bit_errors = expected.map(|m| (m ^ r.payload).count_ones());
    let p_value = r.ln_p.exp().max(f64::MIN_POSITIVE);
    let (detected, message_found) = verdict(r.ln_p, r.ln_p_message, expected, r.payload);
    ExtractReport {
        payload: payload::payload_hex(r.payload),
        message: payload::payload_text(r.payload),
        detected,
        p_value,
        bit_errors,
        message_p_value: r.ln_p_message.map(|l| l.exp().max(f64::MIN_POSITIVE)),
        message_found,
        evidence: r.evidence.to_string(),
        scheme: scheme.to_string(),
        carriers: r.carriers,
        erased_bits: r.erased_bits,
        log10_p_value: r.ln_p / std::f64::consts::LN_10,
        registration_rms_percent: registration.map(|r| r.0),
        overlap: registration.map(|r| r.1),
        erased_vertices: registration.map(|r| r.2),
        original_found: registration.zip(original).map(|(r, m)| {
            let n = m.mesh.vertex_count().max(1);
            1.0 - r.2.min(n) as f64 / n as f64
        }),
        transform: registration.map(|r| TransformReport::from(&r.3)),
        soft: r.soft,
        part: None,
        copies: Vec::new(),
    }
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
    use crate::io;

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

    /// The cow and its copy marked under key "k" with the message "buyer001".
    fn marked_cow() -> (RawMesh, RawMesh) {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let original = io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let embed = crate::pipeline::EmbedOptions { key: "k".into(), message: "buyer001".into(), ..Default::default() };
        let (positions, _) = crate::pipeline::embed_mesh(&original, &embed).unwrap();
        let marked = RawMesh { positions, triangles: original.triangles.clone() };
        (original, marked)
    }

    #[test]
    fn a_near_message_is_not_found_where_another_one_decodes() {
        let (original, marked) = marked_cow();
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

    #[test]
    fn a_read_as_is_pays_for_both_structures_as_the_full_search_does() {
        let (_, marked) = marked_cow();
        let prepared = prepare_suspect(&marked, None, None).unwrap();
        let SuspectEvidence::Blind(model) = &prepared.evidence else { panic!("a blind suspect") };
        assert!(model.has_legacy());
        let opts = ExtractOptions { key: "k".into(), message: Some("buyer001".into()), ..Default::default() };
        let [full, as_is] =
            [Search::Full, Search::AsIs].map(|s| read_prepared_searching(&prepared, None, &opts, s).unwrap());
        // The current structure finds the mark beyond doubt, so the full search stops at its
        // first reading, which pays for the legacy one it would have read next.
        assert!(full.log10_p_value < DECISIVE_LOG10_P, "{}", full.log10_p_value);
        assert_eq!(
            (&as_is.payload, as_is.log10_p_value, as_is.message_p_value),
            (&full.payload, full.log10_p_value, full.message_p_value)
        );
        assert_eq!(as_is.soft.map(|s| s.structures), full.soft.map(|s| s.structures));
    }
}

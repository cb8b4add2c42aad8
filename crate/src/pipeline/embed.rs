//! Embedding: a file or a mesh in, the marked file(s) or positions out, with the distortion
//! measured and, for quantized glTF positions, the mark read back from what was written.

use super::admit::{model_for, scheme_name, weld_for};
use super::{extract_mesh, EmbedOptions, EmbedReport, ExtractOptions, QuantizationCheck};
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::metrics;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::schemes::classic;
use crate::schemes::key::Key;
use crate::schemes::payload;
use crate::schemes::robust;
use crate::spectral::Model;

/// Largest move of a proxy vertex, in RMS moves of the strength (see [`carried`]).
const SPIKE: f64 = 5.0;

/// A proxy's mark carried to every raw vertex (see [`WeldedMesh::unweld`]) and its distortion.
///
/// Blending between cell centres flattens the mark a little, so the moves are scaled back up to
/// the strength's RMS (never by more than 1.5). The Hausdorff figure is the largest move, which
/// bounds it from above: measuring it exactly needs the full mesh's adjacency, the memory the
/// proxy saves.
fn carried(
    mesh: &WeldedMesh,
    raw: &[[f64; 3]],
    proxy_marked: &[[f64; 3]],
    strength: f64,
) -> (Vec<[f64; 3]>, metrics::Distortion) {
    let used: Vec<bool> = mesh.raw_to_welded.iter().map(|&w| w != crate::mesh::UNREFERENCED).collect();
    let diagonal = mesh.bbox_diagonal();
    // A clustered proxy has a few vertices of degree 1 or 2, where the informed field (divided
    // by √degree) peaks; capped at SPIKE times the strength's RMS (it touches about one proxy
    // vertex in ten thousand), the largest move stays well inside the Hausdorff budget.
    let cap = SPIKE * strength / 100.0 * diagonal;
    let capped: Vec<[f64; 3]> = proxy_marked
        .iter()
        .zip(&mesh.positions)
        .map(|(m, p)| {
            let d = crate::numeric::vec3::sub(*m, *p);
            let n = crate::numeric::vec3::norm(d);
            if n > cap {
                std::array::from_fn(|k| p[k] + d[k] * cap / n)
            } else {
                *m
            }
        })
        .collect();
    let mut out = mesh.unweld(raw, &capped);
    // Squared moves summed and their maximum, in one pass; the gain scales both.
    let (sum, max, n) =
        raw.iter().zip(&out).zip(&used).filter(|(_, &u)| u).fold((0.0, 0.0f64, 0usize), |(s, m, n), ((a, b), _)| {
            let d = crate::numeric::vec3::dist2(*a, *b);
            (s + d, m.max(d), n + 1)
        });
    let (rms, max) = ((sum / n.max(1) as f64).sqrt(), max.sqrt());
    let gain = if rms > 0.0 { (strength / 100.0 * diagonal / rms).clamp(1.0, 1.5) } else { 1.0 };
    if rms > 0.0 {
        for (o, r) in out.iter_mut().zip(raw) {
            *o = std::array::from_fn(|k| r[k] + gain * (o[k] - r[k]));
        }
    }
    let pct = |x: f64| if diagonal > 0.0 { 100.0 * x / diagonal } else { 0.0 };
    let d = metrics::Distortion {
        mrms_percent: pct(gain * rms),
        max_displacement_percent: pct(gain * max),
        hausdorff_percent: pct(gain * max),
    };
    (out, d)
}

/// The default name of a marked copy of `name`: `<stem>.marked.<ext>`, without folders.
pub fn marked_name(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    match base.rsplit_once('.') {
        Some((s, e)) => format!("{s}.marked.{e}"),
        None => format!("{base}.marked"),
    }
}

/// Embeds a mark in a file; returns the new file's bytes (same format) and a report. A `.gltf`
/// with external buffers needs [`embed_files`].
pub fn embed_file(name: &str, bytes: &[u8], opts: &EmbedOptions) -> Result<(Vec<u8>, EmbedReport)> {
    let (mut files, report) = embed_files(name, bytes, &[], &marked_name(name), opts)?;
    if files.len() > 1 {
        return Err(MeshmarkError::InvalidArgument(
            "this glTF keeps its buffers in separate files; the output is several files (embed_files)".into(),
        ));
    }
    Ok((files.remove(0).bytes, report))
}

/// Embeds a mark in a main file read with its `siblings` (a `.gltf`'s external buffers) and
/// returns the output files: the main one named `output_name` first, then each rewritten
/// buffer (see [`io::Document::write_files`]).
pub fn embed_files(
    name: &str,
    bytes: &[u8],
    siblings: &[(String, Vec<u8>)],
    output_name: &str,
    opts: &EmbedOptions,
) -> Result<(Vec<io::OutputFile>, EmbedReport)> {
    let doc = io::read_set(name, bytes, siblings)?;
    let (positions, report) = embed_mesh(doc.mesh(), opts)?;
    write_marked(&doc, siblings, &positions, report, output_name, opts)
}

/// Writes a marked document's files and completes the report: the format, sparse-accessor
/// vertices that could not move, and for quantized glTF positions what reading the written
/// file back finds.
pub(super) fn write_marked(
    doc: &io::Document,
    siblings: &[(String, Vec<u8>)],
    positions: &[[f64; 3]],
    mut report: EmbedReport,
    output_name: &str,
    opts: &EmbedOptions,
) -> Result<(Vec<io::OutputFile>, EmbedReport)> {
    report.format = doc.kind().name().to_string();
    let files = doc.write_files(positions, output_name)?;
    let fixed = doc.gltf().map_or(0, |g| g.fixed_vertices());
    if fixed > 0 {
        report.warnings.push(format!(
            "{fixed} vertices come from a sparse accessor's implicit zeros and have no bytes to rewrite; they were left in place, which weakens the mark"
        ));
    }
    if let Some(bits) = doc.gltf().and_then(|g| g.quantized_bits()) {
        // Rounding to the stored integer grid can erase displacements smaller than one step:
        // read the written file back, blind and against the input, and say what survived.
        let mut set: Vec<(String, Vec<u8>)> = files[1..].iter().map(|f| (f.name.clone(), f.bytes.clone())).collect();
        set.extend(siblings.iter().cloned());
        let written = io::read_set(output_name, &files[0].bytes, &set)?;
        let xo = ExtractOptions {
            key: opts.key.clone(),
            original: None,
            message: Some(opts.message.clone()),
            scheme: opts.scheme.clone(),
        };
        let blind = extract_mesh(written.mesh(), None, &xo)?;
        let informed = extract_mesh(written.mesh(), Some(doc.mesh()), &xo)?;
        let check = QuantizationCheck {
            bits,
            blind_bit_errors: blind.bit_errors.unwrap_or(64),
            informed_bit_errors: informed.bit_errors.unwrap_or(64),
            informed_detected: informed.detected,
        };
        if check.blind_bit_errors > 0 || check.informed_bit_errors > 0 || !check.informed_detected {
            report.warnings.push(format!(
                "positions are stored quantized ({bits}-bit, KHR_mesh_quantization) and the rounding weakens the mark: \
                 read back from the output, {} of 64 bits are wrong blind and {} against the original; \
                 a higher --strength (or float positions) makes it survive",
                check.blind_bit_errors, check.informed_bit_errors
            ));
        }
        report.quantization = Some(check);
    }
    Ok((files, report))
}

/// Embeds a mark in a mesh; returns new positions for every raw vertex (unreferenced ones
/// unchanged) and a report (its `format` left empty).
pub fn embed_mesh(raw: &RawMesh, opts: &EmbedOptions) -> Result<(Vec<[f64; 3]>, EmbedReport)> {
    let scheme = scheme_name(opts.scheme.as_deref())?;
    let payload = payload::parse_message(&opts.message)?;
    let welded = weld_for(scheme, raw)?;
    // Marks are made with the current structure only.
    let model = model_for(scheme, welded, None)?;
    embed_model(&model, scheme, &raw.positions, payload, opts)
}

/// Marks an already built `model` (of the mesh whose raw positions are `raw_positions`) with
/// `payload`; the part of an embed that depends on key and message.
pub(super) fn embed_model(
    model: &Model,
    scheme: &str,
    raw_positions: &[[f64; 3]],
    payload: u64,
    opts: &EmbedOptions,
) -> Result<(Vec<[f64; 3]>, EmbedReport)> {
    let key = Key::from_passphrase(&opts.key);
    let (strength, positions, capacity) = match scheme {
        "classic" => {
            let strength = match opts.strength {
                Some(s) => s,
                None => classic::default_strength(model)?,
            };
            let m = classic::embed(model, &key, payload, strength)?;
            (strength, m.positions, m.capacity)
        }
        _ => {
            let strength = opts.strength.unwrap_or(robust::params::DEFAULT_STRENGTH);
            let m = robust::embed(model, &key, payload, strength)?;
            (strength, m.positions, m.capacity)
        }
    };
    let mesh = &model.mesh;
    let (out, d) = match mesh.reduction() {
        None => {
            let d = metrics::distortion(
                &mesh.positions,
                &positions,
                &mesh.triangles,
                &model.adjacency,
                mesh.bbox_diagonal(),
            );
            (mesh.unweld(raw_positions, &positions), d)
        }
        Some(_) => carried(mesh, raw_positions, &positions, strength),
    };
    let report = EmbedReport {
        scheme: scheme.to_string(),
        strength,
        capacity,
        patches: model.bases.len(),
        vertices: raw_positions.len(),
        welded_vertices: mesh.vertex_count(),
        faces: mesh.triangles.len(),
        payload: payload::payload_hex(payload),
        mrms_percent: d.mrms_percent,
        hausdorff_percent: d.hausdorff_percent,
        max_displacement_percent: d.max_displacement_percent,
        format: String::new(),
        warnings: mesh
            .reduction()
            .map(|r| {
                vec![format!(
                    "this mesh has more than {} welded vertices ({} in the file): the mark was computed on a proxy of {} vertices \
                     and carried to every vertex; it reads back against the original, not blind",
                    crate::mesh::REDUCE_ABOVE,
                    r.full_vertex_count(),
                    mesh.vertex_count()
                )]
            })
            .unwrap_or_default(),
        quantization: None,
    };
    Ok((out, report))
}

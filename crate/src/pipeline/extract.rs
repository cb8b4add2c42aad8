//! File-level operations shared by every front: read a file, weld, run a scheme, measure, write
//! the file back in its own format. The wasm bindings and the native bench call only this.

use super::heap;
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::metrics;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::schemes::classic;
use crate::schemes::key::Key;
use crate::schemes::payload::{self, PAYLOAD_BITS};
use crate::schemes::robust::{self, blind};
use crate::spectral::{Model, ModelPlan, DEFAULT_PATCH_SIZE};
use crate::verify::{correspond, resample};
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

/// Name of the default scheme.
pub const DEFAULT_SCHEME: &str = "robust";

/// Reads and welds a file.
pub fn load(name: &str, bytes: &[u8]) -> Result<(io::Document, WeldedMesh)> {
    let doc = io::read(name, bytes)?;
    let welded = WeldedMesh::weld(doc.mesh())?;
    Ok((doc, welded))
}

/// Checks the scheme name and returns it.
fn scheme_name(scheme: Option<&str>) -> Result<&'static str> {
    match scheme.unwrap_or(DEFAULT_SCHEME) {
        "classic" => Ok("classic"),
        "robust" => Ok("robust"),
        other => Err(MeshmarkError::InvalidArgument(format!("unknown scheme '{other}'; available: robust, classic"))),
    }
}

/// The harmonics a scheme keeps per patch: every one for `classic`, the low band for `robust`.
fn harmonics_for(scheme: &str) -> crate::spectral::Harmonics {
    match scheme {
        "classic" => None,
        _ => Some(robust::harmonics_needed),
    }
}

/// Largest welded vertex count each scheme takes in WebAssembly, whose memory ends at 4 GB: the
/// robust scheme keeps about 2 KB per vertex at its peak, the classic one a dense basis of 4 KB
/// per vertex. Natively there is no limit.
pub const WASM_VERTEX_LIMITS: [(&str, usize); 2] = [("robust", 1_500_000), ("classic", 250_000)];

/// Refuses a mesh of `vertices` (welded) that `scheme` cannot hold within `limits`, before any
/// large allocation; `limits` is [`WASM_VERTEX_LIMITS`] in wasm and empty natively.
fn check_size(scheme: &str, vertices: usize, limits: &[(&str, usize)]) -> Result<()> {
    match limits.iter().find(|(s, _)| *s == scheme) {
        Some(&(_, limit)) if vertices > limit => Err(MeshmarkError::TooLarge { vertices, limit }),
        _ => Ok(()),
    }
}

/// Admits a welded mesh of `vertices` for `scheme`: refused beyond the size limits, else its
/// working memory is taken ahead ([`heap::reserve_for`]), so a refused mesh grows nothing.
fn admit(scheme: &str, vertices: usize) -> Result<()> {
    check_size(scheme, vertices, size_limits())?;
    heap::reserve_for(vertices);
    Ok(())
}

fn size_limits() -> &'static [(&'static str, usize)] {
    if cfg!(target_arch = "wasm32") {
        &WASM_VERTEX_LIMITS
    } else {
        &[]
    }
}

/// The model a scheme needs: every harmonic for `classic`, the low band for `robust`.
fn model_for(scheme: &str, mesh: WeldedMesh) -> Result<Model> {
    admit(scheme, mesh.vertex_count())?;
    ModelPlan::new(mesh, DEFAULT_PATCH_SIZE, harmonics_for(scheme)).finish(&mut |_, _| {})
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
fn write_marked(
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
    let welded = WeldedMesh::weld(raw)?;
    let model = model_for(scheme, welded)?;
    embed_model(&model, scheme, &raw.positions, payload, opts)
}

/// Marks an already built `model` (of the mesh whose raw positions are `raw_positions`) with
/// `payload`; the part of an embed that depends on key and message.
fn embed_model(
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
            let strength = opts.strength.unwrap_or(robust::DEFAULT_STRENGTH);
            let m = robust::embed(model, &key, payload, strength)?;
            (strength, m.positions, m.capacity)
        }
    };
    let mesh = &model.mesh;
    let d = metrics::distortion(&mesh.positions, &positions, &mesh.triangles, &model.adjacency, mesh.bbox_diagonal());
    let out = mesh.unweld(raw_positions, &positions);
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
        warnings: Vec::new(),
        quantization: None,
    };
    Ok((out, report))
}

/// Progress of a long operation: `(phase, done, total)`, e.g. `("spectra", 12, 70)`.
pub type Progress<'a> = &'a mut dyn FnMut(&str, usize, usize);

/// A mesh prepared once for many operations: read, welded and partitioned, with its patch bases
/// computed here ([`Prepared::model`]) or installed from workers ([`Prepared::plan`]). A shop
/// marks one copy per buyer from it ([`Prepared::embed_files`]): only the key- and
/// message-dependent part runs per copy. As an original it reads any number of suspects
/// ([`Prepared::extract_against`]); as a suspect it is read blind ([`Prepared::extract_blind`]).
pub struct Prepared {
    scheme: &'static str,
    name: String,
    doc: Option<io::Document>,
    raw: Option<RawMesh>,
    siblings: Vec<(String, Vec<u8>)>,
    plan: Option<ModelPlan>,
    model: Option<Model>,
}

impl Prepared {
    /// Reads a file (with a `.gltf`'s `siblings`) and partitions it for `scheme` (`None`: default).
    pub fn from_file(
        name: &str,
        bytes: &[u8],
        siblings: &[(String, Vec<u8>)],
        scheme: Option<&str>,
    ) -> Result<Prepared> {
        let doc = io::read_set(name, bytes, siblings)?;
        let mut p = Prepared::build(doc.mesh(), scheme)?;
        p.doc = Some(doc);
        p.name = name.to_string();
        p.siblings = siblings.to_vec();
        Ok(p)
    }

    /// Partitions a mesh given as arrays for `scheme` (`None`: default).
    pub fn from_mesh(raw: RawMesh, scheme: Option<&str>) -> Result<Prepared> {
        raw.validate()?;
        let mut p = Prepared::build(&raw, scheme)?;
        p.raw = Some(raw);
        Ok(p)
    }

    fn build(raw: &RawMesh, scheme: Option<&str>) -> Result<Prepared> {
        let scheme = scheme_name(scheme)?;
        let welded = WeldedMesh::weld(raw)?;
        admit(scheme, welded.vertex_count())?;
        let plan = ModelPlan::new(welded, DEFAULT_PATCH_SIZE, harmonics_for(scheme));
        Ok(Prepared {
            scheme,
            name: String::new(),
            doc: None,
            raw: None,
            siblings: Vec::new(),
            plan: Some(plan),
            model: None,
        })
    }

    /// The file's name (empty for arrays).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scheme this mesh was prepared for.
    pub fn scheme(&self) -> &'static str {
        self.scheme
    }

    /// The mesh as read (file order).
    pub fn raw(&self) -> &RawMesh {
        match (&self.doc, &self.raw) {
            (Some(d), _) => d.mesh(),
            (None, Some(r)) => r,
            (None, None) => unreachable!("a prepared mesh has a document or arrays"),
        }
    }

    /// The welded mesh.
    pub fn welded(&self) -> &WeldedMesh {
        match (&self.model, &self.plan) {
            (Some(m), _) => &m.mesh,
            (None, Some(p)) => p.mesh(),
            (None, None) => unreachable!("a prepared mesh has a plan or a model"),
        }
    }

    /// The plan whose patch jobs workers may solve, until the model is finished.
    pub fn plan(&mut self) -> Option<&mut ModelPlan> {
        self.plan.as_mut()
    }

    /// Number of patches.
    pub fn patch_count(&self) -> usize {
        match (&self.model, &self.plan) {
            (Some(m), _) => m.bases.len(),
            (_, Some(p)) => p.patch_count(),
            _ => 0,
        }
    }

    /// The finished model, computing the bases still missing (reported as phase "spectra").
    pub fn model(&mut self, progress: Progress) -> Result<&Model> {
        if let Some(plan) = self.plan.take() {
            self.model = Some(plan.finish(&mut |d, t| progress("spectra", d, t))?);
        }
        Ok(self.model.as_ref().expect("the plan became the model"))
    }

    fn check_scheme(&self, scheme: &Option<String>) -> Result<()> {
        match scheme.as_deref() {
            Some(s) if scheme_name(Some(s))? != self.scheme => Err(MeshmarkError::InvalidArgument(format!(
                "this mesh was prepared for the {} scheme, not {s}",
                self.scheme
            ))),
            _ => Ok(()),
        }
    }

    /// Marks a copy: new positions for every raw vertex and the report (its `format` empty).
    pub fn embed_positions(&mut self, opts: &EmbedOptions, progress: Progress) -> Result<(Vec<[f64; 3]>, EmbedReport)> {
        self.check_scheme(&opts.scheme)?;
        let payload = payload::parse_message(&opts.message)?;
        let scheme = self.scheme;
        self.model(progress)?;
        progress("mark", 0, 1);
        let model = self.model.as_ref().expect("finished above");
        let out = embed_model(model, scheme, self.raw().positions.as_slice(), payload, opts)?;
        progress("mark", 1, 1);
        Ok(out)
    }

    /// Marks a copy of the prepared file and writes it in its own format (see [`embed_files`]).
    pub fn embed_files(
        &mut self,
        opts: &EmbedOptions,
        output_name: &str,
        progress: Progress,
    ) -> Result<(Vec<io::OutputFile>, EmbedReport)> {
        if self.doc.is_none() {
            return Err(MeshmarkError::InvalidArgument(
                "this mesh was prepared from arrays, not a file; use embed_positions".into(),
            ));
        }
        let (positions, report) = self.embed_positions(opts, progress)?;
        progress("write", 0, 1);
        let doc = self.doc.as_ref().expect("checked above");
        let out = write_marked(doc, &self.siblings, &positions, report, output_name, opts)?;
        progress("write", 1, 1);
        Ok(out)
    }

    /// Reads this mesh as a suspect, blind.
    pub fn extract_blind(&mut self, opts: &ExtractOptions, progress: Progress) -> Result<ExtractReport> {
        self.check_scheme(&opts.scheme)?;
        let scheme = self.scheme;
        self.model(progress)?;
        // Lent to the reader and taken back, not cloned: a model holds every patch's basis.
        let model = self.model.take().expect("finished above");
        let prepared = PreparedSuspect { scheme, evidence: SuspectEvidence::Blind(Box::new(model)) };
        let report = read_prepared(&prepared, None, opts);
        if let SuspectEvidence::Blind(model) = prepared.evidence {
            self.model = Some(*model);
        }
        report
    }

    /// Reads `suspect` against this mesh as the original (informed).
    pub fn extract_against(
        &mut self,
        suspect: &RawMesh,
        opts: &ExtractOptions,
        progress: Progress,
    ) -> Result<ExtractReport> {
        self.check_scheme(&opts.scheme)?;
        let scheme = self.scheme;
        // Registration and resampling need only the welded original, so they run before its
        // bases are computed: their scratch memory is freed first and reused by the bases,
        // which keeps the peak down on big meshes.
        progress("registration", 0, 1);
        let prepared = prepare_suspect_against(suspect, Some(self.welded()), scheme)?;
        progress("registration", 1, 1);
        let model = self.model(progress)?;
        read_prepared(&prepared, Some(model), opts)
    }
}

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
    scheme: &'static str,
    evidence: SuspectEvidence,
}

enum SuspectEvidence {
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
fn prepare_suspect_against(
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
            let soft = robust::read_informed(model, &key, positions, found);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn meshes_beyond_the_wasm_limits_are_refused_before_any_work() {
        assert!(check_size("robust", 1_500_000, &WASM_VERTEX_LIMITS).is_ok());
        let e = check_size("robust", 5_000_000, &WASM_VERTEX_LIMITS).unwrap_err();
        assert_eq!(e.code(), "TOO_LARGE");
        assert!(e.to_string().contains("5000000 vertices"), "{e}");
        assert!(check_size("classic", 300_000, &WASM_VERTEX_LIMITS).is_err());
        // Natively nothing is refused.
        assert!(check_size("robust", 50_000_000, size_limits()).is_ok());
    }
}

//! A mesh prepared once for many operations (a shop's per-buyer copies, a batch of suspects
//! against one original, workers solving the bases): the pipeline's stateful entry point.

use super::admit::{legacy_for, plan_for, scheme_name, weld_for};
use super::embed::{embed_model, write_marked};
use super::extract::{prepare_suspect, prepare_suspect_against, PreparedSuspect, SuspectEvidence};
use super::{read_prepared, EmbedOptions, EmbedReport, ExtractOptions, ExtractReport, Progress};
use crate::error::{MeshmarkError, Result};
use crate::io;
use crate::mesh::{RawMesh, WeldedMesh};
use crate::schemes::payload;
use crate::spectral::{Model, ModelPlan};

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
    /// Whether the legacy structure was looked for (see [`Prepared::keep_legacy`]).
    legacy_kept: bool,
}

/// What marking or a blind read says after [`Prepared::release_file`].
fn released() -> MeshmarkError {
    MeshmarkError::InvalidArgument(
        "this mesh was prepared as an original only (its file was released); prepare it again to mark or read it"
            .into(),
    )
}

impl Prepared {
    /// Reads a file (with a `.gltf`'s `siblings`) and partitions it for `scheme` (`None`: default).
    pub fn from_file(
        name: &str,
        bytes: &[u8],
        siblings: &[(String, Vec<u8>)],
        scheme: Option<&str>,
    ) -> Result<Prepared> {
        Prepared::from_file_owned(name, bytes.to_vec(), siblings, scheme)
    }

    /// [`Prepared::from_file`] taking the bytes, which an OBJ, PLY, OFF or STL document then keeps
    /// without a copy.
    pub fn from_file_owned(
        name: &str,
        bytes: Vec<u8>,
        siblings: &[(String, Vec<u8>)],
        scheme: Option<&str>,
    ) -> Result<Prepared> {
        let doc = io::read_set_owned(name, bytes, siblings)?;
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
        let welded = weld_for(scheme, raw)?;
        let plan = plan_for(scheme, welded, None)?;
        Ok(Prepared {
            scheme,
            name: String::new(),
            doc: None,
            raw: None,
            siblings: Vec::new(),
            plan: Some(plan),
            model: None,
            legacy_kept: false,
        })
    }

    /// Welds the raw mesh the legacy way, once, for reads of marks made with that structure:
    /// before the first read and before the file is released, never for marking (a shop's
    /// copies need none). The legacy mesh is decomposed only if a read needs it.
    fn keep_legacy(&mut self) {
        if self.legacy_kept {
            return;
        }
        self.legacy_kept = true;
        let Ok(raw) = self.raw() else { return };
        let Some(legacy) = legacy_for(self.scheme, raw, self.welded()) else { return };
        if let Some(model) = self.model.as_mut() {
            model.set_legacy(legacy);
        } else if let Some(plan) = self.plan.take() {
            self.plan = Some(plan.with_legacy(legacy));
        }
    }

    /// The file's name (empty for arrays).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The scheme this mesh was prepared for.
    pub fn scheme(&self) -> &'static str {
        self.scheme
    }

    /// The mesh as read (file order). Fails once [`Prepared::release_file`] dropped it.
    pub fn raw(&self) -> Result<&RawMesh> {
        match (&self.doc, &self.raw) {
            (Some(d), _) => Ok(d.mesh()),
            (None, Some(r)) => Ok(r),
            (None, None) => Err(released()),
        }
    }

    /// Drops the file and its raw mesh, keeping the welded mesh (or proxy) and its bases: all an
    /// original needs to read suspects. On a 10 M-vertex scan that is about 1 GB less held
    /// while the suspect is read. Marking it or reading it blind then fails.
    pub fn release_file(&mut self) {
        self.keep_legacy();
        self.doc = None;
        self.raw = None;
        self.siblings = Vec::new();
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
        let out = embed_model(model, scheme, self.raw()?.positions.as_slice(), payload, opts)?;
        progress("mark", 1, 1);
        Ok(out)
    }

    /// Marks a copy of the prepared file and writes it in its own format (see [`embed_files`](super::embed_files)).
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
        self.keep_legacy();
        let scheme = self.scheme;
        self.model(progress)?;
        // Lent to the reader and taken back, not cloned: a model holds every patch's basis.
        let model = self.model.take().expect("finished above");
        let prepared = PreparedSuspect::new(scheme, SuspectEvidence::Blind(Box::new(model)), None);
        let report = match (&self.doc, &self.raw) {
            (Some(doc), _) => Ok((doc.mesh(), doc.parts(), doc.other_placements())),
            (None, Some(raw)) => Ok((raw, &[][..], Vec::new())),
            (None, None) => Err(released()),
        }
        .and_then(|(raw, parts, placements)| {
            let pieces = super::places::pieces_of(raw, parts, None);
            let places = super::places::Places { parts, placements: &placements, pieces: &pieces };
            super::places::best_of_parts(Some(&prepared), raw, &places, None, opts, |part| {
                prepare_suspect(part, None, Some(scheme))
            })
        });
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
        self.keep_legacy();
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

    /// [`Prepared::extract_against`] for a suspect file: its named parts (OBJ objects and
    /// groups, glTF meshes) are registered and read on their own as well, and, when none shows
    /// the mark, the places among its connected pieces shaped and sized like this mesh (see
    /// [`super::best_of_parts`]).
    pub fn extract_against_file(
        &mut self,
        suspect: &io::Document,
        opts: &ExtractOptions,
        progress: Progress,
    ) -> Result<ExtractReport> {
        self.keep_legacy();
        let pieces = super::places::pieces_of(suspect.mesh(), suspect.parts(), Some(self.welded()));
        if suspect.parts().is_empty() && pieces.is_empty() {
            return self.extract_against(suspect.mesh(), opts, progress);
        }
        let scheme = self.scheme;
        // The model holds the welded original every place registers onto.
        let model = self.model(progress)?;
        let places = super::places::Places { parts: suspect.parts(), placements: &[], pieces: &pieces };
        super::places::best_of_parts(None, suspect.mesh(), &places, Some(model), opts, |part| {
            prepare_suspect_against(part, Some(&model.mesh), scheme)
        })
    }
}

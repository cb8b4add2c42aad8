//! A file read into a [`RawMesh`] together with what writing it back needs, and the write: the
//! same bytes but for the vertex positions (and what depends on them).

use super::gltf::{self, OutputFile};
use super::kind::{detect, FormatKind};
use super::{obj, off, ply, stl, threemf};
use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

/// A parsed file: its mesh plus what is needed to write it back unchanged but for positions.
#[derive(Debug, Clone)]
pub struct Document {
    kind: FormatKind,
    mesh: RawMesh,
    inner: Inner,
}

#[derive(Debug, Clone)]
enum Inner {
    Obj(obj::ObjDoc),
    Ply(ply::PlyDoc),
    Off(off::OffDoc),
    Stl(stl::StlDoc),
    Gltf(gltf::GltfDoc),
    ThreeMf(threemf::ThreeMfDoc),
}

/// Reads a file's bytes; `name` decides the format (by extension, else by content) and appears
/// in no message. A `.gltf` whose buffers are separate files needs [`read_set`].
pub fn read(name: &str, bytes: &[u8]) -> Result<Document> {
    read_set(name, bytes, &[])
}

/// Reads a main file with the sibling files it refers to (a `.gltf`'s external buffers), given
/// as (name, bytes); a name is matched against the URI by its relative path or its last
/// component. Formats without references ignore `siblings`.
pub fn read_set(name: &str, bytes: &[u8], siblings: &[(String, Vec<u8>)]) -> Result<Document> {
    read_set_from(name, Bytes::Borrowed(bytes), siblings)
}

/// [`read_set`] taking the main file's bytes: OBJ, PLY, OFF and STL documents keep them without
/// a copy (a scan's file is hundreds of megabytes).
pub fn read_set_owned(name: &str, bytes: Vec<u8>, siblings: &[(String, Vec<u8>)]) -> Result<Document> {
    read_set_from(name, Bytes::Owned(bytes), siblings)
}

enum Bytes<'a> {
    Borrowed(&'a [u8]),
    Owned(Vec<u8>),
}

impl Bytes<'_> {
    fn get(&self) -> &[u8] {
        match self {
            Bytes::Borrowed(b) => b,
            Bytes::Owned(b) => b,
        }
    }
}

fn read_set_from(name: &str, input: Bytes, siblings: &[(String, Vec<u8>)]) -> Result<Document> {
    let bytes = input.get();
    let kind = detect(name, bytes)?;
    if bytes.is_empty() {
        return Err(MeshmarkError::Parse { format: kind.name(), detail: "the file is empty (0 bytes)".into() });
    }
    let (mesh, inner) = match kind {
        FormatKind::Obj => {
            let (m, d) = match input {
                Bytes::Owned(b) => obj::read_owned(b)?,
                Bytes::Borrowed(b) => obj::read(b)?,
            };
            (m, Inner::Obj(d))
        }
        FormatKind::Ply => {
            let (m, d) = match input {
                Bytes::Owned(b) => ply::read_owned(b)?,
                Bytes::Borrowed(b) => ply::read(b)?,
            };
            (m, Inner::Ply(d))
        }
        FormatKind::Off => {
            let (m, d) = match input {
                Bytes::Owned(b) => off::read_owned(b)?,
                Bytes::Borrowed(b) => off::read(b)?,
            };
            (m, Inner::Off(d))
        }
        FormatKind::Stl => {
            let (m, d) = match input {
                Bytes::Owned(b) => stl::read_owned(b)?,
                Bytes::Borrowed(b) => stl::read(b)?,
            };
            (m, Inner::Stl(d))
        }
        FormatKind::Glb | FormatKind::Gltf => {
            let (m, d) = gltf::read(bytes, kind == FormatKind::Glb, siblings)?;
            (m, Inner::Gltf(d))
        }
        FormatKind::ThreeMf => {
            let (m, d) = threemf::read(bytes)?;
            (m, Inner::ThreeMf(d))
        }
    };
    Ok(Document { kind, mesh, inner })
}

impl Document {
    /// The format this document was read as.
    pub fn kind(&self) -> FormatKind {
        self.kind
    }

    /// The file's named parts (OBJ objects and groups, glTF meshes, 3MF mesh objects) when it has
    /// two or more; empty otherwise and for the other formats.
    pub fn parts(&self) -> &[super::common::Part] {
        match &self.inner {
            Inner::Obj(d) => &d.parts,
            Inner::Gltf(d) => &d.parts,
            Inner::ThreeMf(d) => &d.parts,
            _ => &[],
        }
    }

    /// The mesh again with every glTF mesh the scene shows more than once (every 3MF object the
    /// build uses more than once) placed by another of its instances (see
    /// [`gltf::GltfDoc::other_placements`], [`threemf::ThreeMfDoc::other_placements`]), each with
    /// a name; empty for other formats and for files without instancing.
    pub fn other_placements(&self) -> Vec<(String, RawMesh)> {
        let moved = match &self.inner {
            Inner::Gltf(d) => d.other_placements(&self.mesh),
            Inner::ThreeMf(d) => d.other_placements(&self.mesh),
            _ => Vec::new(),
        };
        moved
            .into_iter()
            .map(|(name, positions)| (name, RawMesh { positions, triangles: self.mesh.triangles.clone() }))
            .collect()
    }

    /// The mesh as the file lists it.
    pub fn mesh(&self) -> &RawMesh {
        &self.mesh
    }

    /// The glTF details of a glTF or GLB document.
    pub fn gltf(&self) -> Option<&gltf::GltfDoc> {
        match &self.inner {
            Inner::Gltf(d) => Some(d),
            _ => None,
        }
    }

    /// The file again, with `positions` (one per raw vertex) in place of the original ones.
    /// Unchanged positions give back the input byte for byte; a changed one rewrites only its
    /// coordinates (in text, the shortest number that reads back as the exact `f64`; in binary,
    /// the coordinate's own type) and, for STL, its facets' normals; for glTF, the POSITION
    /// bytes and those accessors' `min`/`max`. A `.gltf` whose changed buffers are separate
    /// files cannot be one file: use [`Document::write_files`].
    pub fn write(&self, positions: &[[f64; 3]]) -> Result<Vec<u8>> {
        let mut files = self.write_files(positions, &format!("out.{}", self.kind.extension()))?;
        if files.len() > 1 {
            return Err(MeshmarkError::InvalidArgument(
                "this glTF keeps its buffers in separate files; the output is several files (write_files)".into(),
            ));
        }
        Ok(files.remove(0).bytes)
    }

    /// The output file(s) with `positions` in place of the original ones: the main file named
    /// `main_name` first, then (glTF only) each rewritten external buffer, named after
    /// `main_name`'s stem (`stem.bin`, or `stem_N.bin` for buffer N when several change).
    pub fn write_files(&self, positions: &[[f64; 3]], main_name: &str) -> Result<Vec<OutputFile>> {
        if positions.len() != self.mesh.positions.len() {
            return Err(MeshmarkError::InvalidArgument(format!(
                "expected {} positions, got {}",
                self.mesh.positions.len(),
                positions.len()
            )));
        }
        if let Some(v) = positions.iter().position(|p| !p.iter().all(|c| c.is_finite())) {
            return Err(MeshmarkError::NonFinite { vertex: v });
        }
        let original = &self.mesh.positions;
        let bytes = match &self.inner {
            Inner::Obj(d) => d.write(original, positions),
            Inner::Ply(d) => d.write(original, positions),
            Inner::Off(d) => d.write(original, positions),
            Inner::Stl(d) => d.write(original, positions),
            Inner::Gltf(d) => return d.write_files(original, positions, main_name),
            Inner::ThreeMf(d) => d.write(original, positions)?,
        };
        Ok(vec![OutputFile { name: main_name.to_string(), bytes }])
    }
}

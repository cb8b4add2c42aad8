//! Mesh file formats: detect a file's format (extension, then content), read it into a
//! [`RawMesh`], and write it back with only vertex positions changed, every other byte kept.
//! One submodule per format; `common` holds the shared tokenizer, number text and edit list.

use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

mod common;
pub mod fresh;
pub mod gltf;
pub mod obj;
pub mod off;
pub mod ply;
pub mod stl;

#[cfg(test)]
mod tests;

/// The formats meshmark reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FormatKind {
    /// Wavefront OBJ.
    Obj,
    /// Stanford PLY (ASCII, binary little or big endian).
    Ply,
    /// Object File Format.
    Off,
    /// STL (ASCII or binary).
    Stl,
    /// Binary glTF 2.0 (`.glb`).
    Glb,
    /// glTF 2.0 JSON (`.gltf`), buffers embedded as data URIs or in sibling files.
    Gltf,
}

impl FormatKind {
    /// Display name, e.g. "OBJ".
    pub fn name(self) -> &'static str {
        match self {
            FormatKind::Obj => "OBJ",
            FormatKind::Ply => "PLY",
            FormatKind::Off => "OFF",
            FormatKind::Stl => "STL",
            FormatKind::Glb => "GLB",
            FormatKind::Gltf => "glTF",
        }
    }

    /// The usual file extension, lowercase and without the dot, e.g. "obj".
    pub fn extension(self) -> &'static str {
        match self {
            FormatKind::Obj => "obj",
            FormatKind::Ply => "ply",
            FormatKind::Off => "off",
            FormatKind::Stl => "stl",
            FormatKind::Glb => "glb",
            FormatKind::Gltf => "gltf",
        }
    }
}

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
}

pub use gltf::OutputFile;

/// Tells the format from the file name's extension (`.obj`, `.ply`, `.off`, `.stl`, `.glb`,
/// `.gltf`, any case); when the name does not say, from the content: the `glTF` or `ply` magic,
/// a JSON object with an `asset`, an `OFF` keyword, a binary STL's exact size or an ASCII
/// `solid`, OBJ statements.
pub fn detect(name: &str, bytes: &[u8]) -> Result<FormatKind> {
    let lower = name.to_ascii_lowercase();
    let ext = lower.rsplit_once('.').map(|(_, e)| e).unwrap_or("");
    match ext {
        "obj" => return Ok(FormatKind::Obj),
        "ply" => return Ok(FormatKind::Ply),
        "off" => return Ok(FormatKind::Off),
        "stl" => return Ok(FormatKind::Stl),
        "glb" => return Ok(FormatKind::Glb),
        "gltf" => return Ok(FormatKind::Gltf),
        _ => {}
    }
    if let Some(kind) = sniff(bytes) {
        return Ok(kind);
    }
    Err(MeshmarkError::UnknownFormat {
        hint: match (ext.is_empty(), bytes.is_empty()) {
            (_, true) => "empty file".into(),
            (true, false) => "no extension, content not recognised".into(),
            (false, false) => format!(".{ext}, content not recognised"),
        },
    })
}

/// Guesses the format from the first bytes alone.
fn sniff(bytes: &[u8]) -> Option<FormatKind> {
    if bytes.starts_with(b"glTF") {
        return Some(FormatKind::Glb);
    }
    let head = &bytes[common::bom_len(bytes)..bytes.len().min(1 << 12)];
    if head.iter().find(|c| !c.is_ascii_whitespace()) == Some(&b'{') && head.windows(7).any(|w| w == b"\"asset\"") {
        return Some(FormatKind::Gltf);
    }
    if bytes.starts_with(b"ply") && matches!(bytes.get(3), Some(b'\n' | b'\r' | b' ')) {
        return Some(FormatKind::Ply);
    }
    if stl::sniff(bytes) {
        return Some(FormatKind::Stl);
    }
    if off::sniff(bytes) {
        return Some(FormatKind::Off);
    }
    if obj::sniff(bytes) {
        return Some(FormatKind::Obj);
    }
    None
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
    let kind = detect(name, bytes)?;
    if bytes.is_empty() {
        return Err(MeshmarkError::Parse { format: kind.name(), detail: "the file is empty (0 bytes)".into() });
    }
    let (mesh, inner) = match kind {
        FormatKind::Obj => {
            let (m, d) = obj::read(bytes)?;
            (m, Inner::Obj(d))
        }
        FormatKind::Ply => {
            let (m, d) = ply::read(bytes)?;
            (m, Inner::Ply(d))
        }
        FormatKind::Off => {
            let (m, d) = off::read(bytes)?;
            (m, Inner::Off(d))
        }
        FormatKind::Stl => {
            let (m, d) = stl::read(bytes)?;
            (m, Inner::Stl(d))
        }
        FormatKind::Glb | FormatKind::Gltf => {
            let (m, d) = gltf::read(bytes, kind == FormatKind::Glb, siblings)?;
            (m, Inner::Gltf(d))
        }
    };
    Ok(Document { kind, mesh, inner })
}

impl Document {
    /// The format this document was read as.
    pub fn kind(&self) -> FormatKind {
        self.kind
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
        };
        Ok(vec![OutputFile { name: main_name.to_string(), bytes }])
    }
}

//! Mesh file formats: detect a file's format, read it into a [`RawMesh`], and write it back with
//! only vertex positions changed (everything else kept as the format allows).

use crate::error::{MeshmarkError, Result};
use crate::mesh::RawMesh;

pub mod obj;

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
}

impl FormatKind {
    /// Display name, e.g. "OBJ".
    pub fn name(self) -> &'static str {
        match self {
            FormatKind::Obj => "OBJ",
            FormatKind::Ply => "PLY",
            FormatKind::Off => "OFF",
            FormatKind::Stl => "STL",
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
}

/// Tells the format from the file name's extension, falling back to the first bytes.
pub fn detect(name: &str, bytes: &[u8]) -> Result<FormatKind> {
    let lower = name.to_ascii_lowercase();
    let ext = lower.rsplit_once('.').map(|(_, e)| e).unwrap_or("");
    match ext {
        "obj" => return Ok(FormatKind::Obj),
        "ply" => return Ok(FormatKind::Ply),
        "off" => return Ok(FormatKind::Off),
        "stl" => return Ok(FormatKind::Stl),
        _ => {}
    }
    if bytes.starts_with(b"ply") {
        return Ok(FormatKind::Ply);
    }
    Err(MeshmarkError::UnknownFormat {
        hint: if ext.is_empty() {
            "no extension".into()
        } else {
            format!(".{ext}")
        },
    })
}

/// Reads a file's bytes; `name` decides the format (by extension) and appears in no message.
pub fn read(name: &str, bytes: &[u8]) -> Result<Document> {
    let kind = detect(name, bytes)?;
    let (mesh, inner) = match kind {
        FormatKind::Obj => {
            let (m, d) = obj::read(bytes)?;
            (m, Inner::Obj(d))
        }
        other => {
            return Err(MeshmarkError::UnknownFormat {
                hint: format!("{} not supported yet", other.name()),
            })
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

    /// The file again, with `positions` (one per raw vertex) in place of the original ones.
    pub fn write(&self, positions: &[[f64; 3]]) -> Result<Vec<u8>> {
        if positions.len() != self.mesh.positions.len() {
            return Err(MeshmarkError::InvalidArgument(format!(
                "expected {} positions, got {}",
                self.mesh.positions.len(),
                positions.len()
            )));
        }
        match &self.inner {
            Inner::Obj(d) => Ok(d.write(positions)),
        }
    }
}

//! Which format a file is: the formats meshmark reads and writes, told from the file name's
//! extension, else from the first bytes.

use super::{common, obj, off, stl, threemf};
use crate::error::{MeshmarkError, Result};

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
    /// 3MF package (`.3mf`): a ZIP whose model part lists the meshes the build prints.
    ThreeMf,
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
            FormatKind::ThreeMf => "3MF",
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
            FormatKind::ThreeMf => "3mf",
        }
    }
}

/// Tells the format from the file name's extension (`.obj`, `.ply`, `.off`, `.stl`, `.glb`,
/// `.gltf`, `.3mf`, any case); when the name does not say, from the content: the `glTF` or `ply` magic,
/// a ZIP naming a `.model` part (3MF),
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
        "3mf" => return Ok(FormatKind::ThreeMf),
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
    if threemf::sniff(bytes) {
        return Some(FormatKind::ThreeMf);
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

//! The attack suite applied to files, for the CLI's `meshmark attack` and the app's robustness
//! report: read a mesh file, apply one attack, write the result (in place where the attack only
//! moves vertices and the format stays, else as a new file of the chosen format).

use crate::error::{MeshmarkError, Result};
use crate::io::{self, FormatKind};
use serde::Serialize;

/// What an attack did to a file, with the names the CLI's JSON uses.
#[derive(Debug, Clone, Serialize)]
#[serde(rename_all = "camelCase")]
pub struct AttackReport {
    /// Attack name.
    pub attack: String,
    /// Level applied (ignored by attacks without one).
    pub level: f64,
    /// Seed of the attack's randomness.
    pub seed: u64,
    /// Format of the output, e.g. "OBJ".
    pub format: String,
    /// The output is the input file with only vertex positions changed.
    pub in_place: bool,
    /// Vertices in the input file.
    pub input_vertices: usize,
    /// Triangles in the input file.
    pub input_faces: usize,
    /// Vertices in the output.
    pub vertices: usize,
    /// Triangles in the output.
    pub faces: usize,
}

/// Applies attack `name` at `level` (see [`super::apply`]) to the file `name_in`, writing a file
/// named like `out_name` (its extension picks the format; `None` keeps the input's).
///
/// ```
/// let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
/// let (out, report) = meshmark::attack::file::attack_file("tet.obj", obj, "noise", 0.5, 7, None).unwrap();
/// assert!(report.in_place);
/// assert_eq!(report.vertices, 4);
/// assert_ne!(out, obj.to_vec());
/// ```
pub fn attack_file(
    name_in: &str,
    bytes: &[u8],
    attack: &str,
    level: f64,
    seed: u64,
    out_name: Option<&str>,
) -> Result<(Vec<u8>, AttackReport)> {
    let doc = io::read(name_in, bytes)?;
    let kind = match out_name {
        Some(n) => kind_for_name(n)?,
        None => doc.kind(),
    };
    let attacked = super::apply(attack, level, doc.mesh(), seed)?;
    let in_place = kind == doc.kind() && super::moves_vertices_only(attack);
    let out = if in_place { doc.write(&attacked.positions)? } else { io::fresh::write_new(kind, &attacked) };
    let report = AttackReport {
        attack: attack.to_string(),
        level,
        seed,
        format: kind.name().to_string(),
        in_place,
        input_vertices: doc.mesh().positions.len(),
        input_faces: doc.mesh().triangles.len(),
        vertices: attacked.positions.len(),
        faces: attacked.triangles.len(),
    };
    Ok((out, report))
}

/// The format an output file name asks for, by its extension alone.
fn kind_for_name(name: &str) -> Result<FormatKind> {
    // With no content to look at, detect decides by the extension or fails.
    io::detect(name, &[])
        .map_err(|_| MeshmarkError::InvalidArgument(format!("cannot tell the output format from the name '{name}'")))
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID: &str = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0.5\nv 2 1 0\nv 0 2 0\nv 1 2 0\nv 2 2 0\n\
        f 1 2 5\nf 1 5 4\nf 2 3 6\nf 2 6 5\nf 4 5 8\nf 4 8 7\nf 5 6 9\nf 5 9 8\n";

    #[test]
    fn vertex_attacks_rewrite_the_file_in_place() {
        let (out, r) = attack_file("g.obj", GRID.as_bytes(), "smooth", 3.0, 1, None).unwrap();
        assert!(r.in_place);
        let text = String::from_utf8(out).unwrap();
        assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 8);
        assert_ne!(text, GRID);
    }

    #[test]
    fn topology_attacks_write_a_new_file_of_the_asked_format() {
        let (out, r) = attack_file("g.obj", GRID.as_bytes(), "subdivide-midpoint", 0.0, 1, Some("x.ply")).unwrap();
        assert!(!r.in_place);
        assert_eq!(r.format, "PLY");
        assert_eq!(r.faces, 32);
        let doc = io::read("x.ply", &out).unwrap();
        assert_eq!(doc.mesh().triangles.len(), 32);
    }

    #[test]
    fn bad_requests_fail_clearly() {
        let e = attack_file("g.obj", GRID.as_bytes(), "melt", 1.0, 1, None).unwrap_err();
        assert!(e.to_string().contains("unknown attack 'melt'"), "{e}");
        let e = attack_file("g.obj", GRID.as_bytes(), "noise", 0.1, 1, Some("out.xyz")).unwrap_err();
        assert!(e.to_string().contains("out.xyz"), "{e}");
    }
}

//! Files written from a mesh alone, with no source file to patch: the output of attacks that
//! change the vertex list or the faces (simplification, subdivision, cropping, reordering). Each
//! format gets its plainest flavour that keeps `f64` coordinates where the format allows.

use super::kind::FormatKind;
use crate::mesh::RawMesh;
use std::fmt::Write as _;

/// A new file of `kind` holding `mesh`: OBJ and OFF as text with the shortest decimal that reads
/// back as the exact `f64`, PLY as binary little endian with `double` coordinates, STL as
/// binary (its `f32` coordinates round the positions; STL has no other kind), glTF as one mesh
/// of one primitive with `f32` positions and `u32` indices (GLB with a BIN chunk, `.gltf` with a
/// data-URI buffer).
pub fn write_new(kind: FormatKind, mesh: &RawMesh) -> Vec<u8> {
    match kind {
        FormatKind::Obj => obj(mesh),
        FormatKind::Off => off(mesh),
        FormatKind::Ply => ply(mesh),
        FormatKind::Stl => stl(mesh),
        FormatKind::Glb => super::gltf::new_glb(mesh),
        FormatKind::Gltf => super::gltf::new_gltf(mesh),
        FormatKind::ThreeMf => super::threemf::write_new(mesh),
    }
}

fn obj(mesh: &RawMesh) -> Vec<u8> {
    let mut s = String::with_capacity(mesh.positions.len() * 40 + mesh.triangles.len() * 20);
    s.push_str("# written by meshmark\n");
    obj_lines(&mut s, mesh, 1);
    s.into_bytes()
}

/// A new OBJ file holding several meshes, an `o` object each (`(name, mesh)`): a scene whose
/// parts a reader tells apart (see [`crate::io::Part`]).
pub fn obj_objects(objects: &[(&str, &RawMesh)]) -> Vec<u8> {
    let mut s = String::new();
    s.push_str("# written by meshmark\n");
    let mut base = 1;
    for (name, mesh) in objects {
        let _ = writeln!(s, "o {name}");
        obj_lines(&mut s, mesh, base);
        base += mesh.positions.len();
    }
    s.into_bytes()
}

/// The `v` and `f` lines of `mesh`, its vertex 0 numbered `base` (OBJ counts from 1).
fn obj_lines(s: &mut String, mesh: &RawMesh, base: usize) {
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in &mesh.triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] as usize + base, t[1] as usize + base, t[2] as usize + base);
    }
}

fn off(mesh: &RawMesh) -> Vec<u8> {
    let mut s = String::with_capacity(mesh.positions.len() * 40 + mesh.triangles.len() * 20);
    let _ = writeln!(s, "OFF\n{} {} 0", mesh.positions.len(), mesh.triangles.len());
    for p in &mesh.positions {
        let _ = writeln!(s, "{} {} {}", p[0], p[1], p[2]);
    }
    for t in &mesh.triangles {
        let _ = writeln!(s, "3 {} {} {}", t[0], t[1], t[2]);
    }
    s.into_bytes()
}

fn ply(mesh: &RawMesh) -> Vec<u8> {
    let header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment written by meshmark\nelement vertex {}\n\
         property double x\nproperty double y\nproperty double z\nelement face {}\n\
         property list uchar int vertex_indices\nend_header\n",
        mesh.positions.len(),
        mesh.triangles.len()
    );
    let mut out = Vec::with_capacity(header.len() + mesh.positions.len() * 24 + mesh.triangles.len() * 13);
    out.extend_from_slice(header.as_bytes());
    for p in &mesh.positions {
        for c in p {
            out.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in &mesh.triangles {
        out.push(3);
        for &i in t {
            out.extend_from_slice(&(i as i32).to_le_bytes());
        }
    }
    out
}

fn stl(mesh: &RawMesh) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = [b' '; 80];
    let label = b"binary STL written by meshmark";
    header[..label.len()].copy_from_slice(label);
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        let corners = t.map(|i| mesh.positions[i as usize]);
        let n = super::stl::normal(&corners);
        for c in n.iter().chain(corners.iter().flatten()) {
            out.extend_from_slice(&(*c as f32).to_le_bytes());
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tet() -> RawMesh {
        RawMesh {
            positions: vec![[0.1, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0 / 3.0, 0.0], [0.0, 0.0, 1.0]],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        }
    }

    #[test]
    fn every_format_reads_back_the_mesh() {
        let mesh = tet();
        for kind in [
            FormatKind::Obj,
            FormatKind::Off,
            FormatKind::Ply,
            FormatKind::Stl,
            FormatKind::Glb,
            FormatKind::Gltf,
            FormatKind::ThreeMf,
        ] {
            let bytes = write_new(kind, &mesh);
            let doc = super::super::read(&format!("t.{}", kind.extension()), &bytes).unwrap();
            assert_eq!(doc.kind(), kind);
            if matches!(kind, FormatKind::Stl | FormatKind::Glb | FormatKind::Gltf) {
                // STL lists every facet's corners; STL and glTF store f32.
                assert_eq!(doc.mesh().triangles.len(), 4);
                assert_eq!(doc.mesh().positions[0], [0.1f32 as f64, 0.0, 0.0]);
            } else {
                assert_eq!(doc.mesh(), &mesh, "{kind:?}");
            }
        }
    }
}

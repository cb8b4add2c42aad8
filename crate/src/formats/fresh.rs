//! Files written from a mesh alone, with no source file to patch: the output of attacks that
//! change the vertex list or the faces (simplification, subdivision, cropping, reordering). Each
//! format gets its plainest flavour that keeps `f64` coordinates where the format allows.

use super::FormatKind;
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
        FormatKind::Glb => gltf(mesh, true),
        FormatKind::Gltf => gltf(mesh, false),
    }
}

fn gltf(mesh: &RawMesh, binary: bool) -> Vec<u8> {
    use super::gltf::container::{base64_encode, write_glb};
    let mut buffer = Vec::with_capacity(mesh.positions.len() * 12 + mesh.triangles.len() * 12);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for p in &mesh.positions {
        for k in 0..3 {
            let c = p[k] as f32;
            lo[k] = lo[k].min(c);
            hi[k] = hi[k].max(c);
            buffer.extend_from_slice(&c.to_le_bytes());
        }
    }
    if mesh.positions.is_empty() {
        (lo, hi) = ([0.0; 3], [0.0; 3]);
    }
    let index_offset = buffer.len();
    for t in &mesh.triangles {
        for i in t {
            buffer.extend_from_slice(&i.to_le_bytes());
        }
    }
    let uri = if binary {
        String::new()
    } else {
        let data = String::from_utf8(base64_encode(&buffer, true)).expect("base64 is ASCII");
        format!(r#","uri":"data:application/octet-stream;base64,{data}""#)
    };
    let json = format!(
        r#"{{"asset":{{"version":"2.0","generator":"meshmark"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],"accessors":[{{"bufferView":0,"componentType":5126,"count":{},"type":"VEC3","min":[{},{},{}],"max":[{},{},{}]}},{{"bufferView":1,"componentType":5125,"count":{},"type":"SCALAR"}}],"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{index_offset},"target":34962}},{{"buffer":0,"byteOffset":{index_offset},"byteLength":{},"target":34963}}],"buffers":[{{"byteLength":{}{uri}}}]}}"#,
        mesh.positions.len(),
        lo[0],
        lo[1],
        lo[2],
        hi[0],
        hi[1],
        hi[2],
        mesh.triangles.len() * 3,
        buffer.len() - index_offset,
        buffer.len(),
    );
    if binary {
        // The BIN chunk's length must be a multiple of 4; positions and indices already are.
        write_glb(json.as_bytes(), None, &[(0x004E_4942, &buffer)])
    } else {
        json.into_bytes()
    }
}

fn obj(mesh: &RawMesh) -> Vec<u8> {
    let mut s = String::with_capacity(mesh.positions.len() * 40 + mesh.triangles.len() * 20);
    s.push_str("# written by meshmark\n");
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p[0], p[1], p[2]);
    }
    for t in &mesh.triangles {
        let _ = writeln!(s, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s.into_bytes()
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
        for kind in
            [FormatKind::Obj, FormatKind::Off, FormatKind::Ply, FormatKind::Stl, FormatKind::Glb, FormatKind::Gltf]
        {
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

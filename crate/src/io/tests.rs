//! Format tests over files: the hand-made fixtures in tests/fixtures/formats, the real meshes in
//! tests/fixtures/meshes (and those meshes converted to PLY, OFF and STL here), malformed
//! variants of each, detection, and a bounded mutation fuzz run with an allocation counter.

use super::*;
use crate::error::MeshmarkError;
use crate::mesh::RawMesh;
use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

fn fixtures(dir: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..").join("tests").join("fixtures").join(dir)
}

fn load(dir: &str, name: &str) -> Vec<u8> {
    std::fs::read(fixtures(dir).join(name)).unwrap_or_else(|e| panic!("{dir}/{name}: {e}"))
}

fn real_meshes() -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(fixtures("meshes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    assert!(v.len() >= 5, "real meshes missing");
    v
}

fn format_fixtures() -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(fixtures("formats"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e != "md"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    assert!(v.len() >= 9, "format fixtures missing");
    v
}

/// A small deterministic generator (SplitMix64) for perturbations and mutations.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Moves about one vertex in `every` by a small random amount; returns the new positions and
/// how many coordinates changed.
fn perturb(p: &[[f64; 3]], every: usize, seed: u64) -> (Vec<[f64; 3]>, usize) {
    let mut rng = Rng(seed);
    let mut out = p.to_vec();
    let mut changed = 0;
    for q in out.iter_mut() {
        if rng.below(every) == 0 {
            for c in q.iter_mut() {
                *c += (rng.unit() - 0.5) * 1e-3;
                changed += 1;
            }
        }
    }
    (out, changed)
}

/// Splits text into alternating token / whitespace runs.
fn runs(b: &[u8]) -> Vec<&[u8]> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let ws = b[i].is_ascii_whitespace();
        let j = b[i..].iter().position(|c| c.is_ascii_whitespace() != ws).map(|k| i + k).unwrap_or(b.len());
        out.push(&b[i..j]);
        i = j;
    }
    out
}

/// For text files: same layout, only number tokens differ, and at most `max_tokens` of them.
fn only_numbers_changed(before: &[u8], after: &[u8], max_tokens: usize) {
    let (a, b) = (runs(before), runs(after));
    assert_eq!(a.len(), b.len(), "token layout changed");
    let mut diff = 0;
    for (x, y) in a.iter().zip(&b) {
        if x != y {
            assert!(
                !x[0].is_ascii_whitespace(),
                "whitespace changed: {:?} -> {:?}",
                String::from_utf8_lossy(x),
                String::from_utf8_lossy(y)
            );
            assert!(
                common::parse_f64(x).is_some() && common::parse_f64(y).is_some(),
                "non-number token changed: {:?} -> {:?}",
                String::from_utf8_lossy(x),
                String::from_utf8_lossy(y)
            );
            diff += 1;
        }
    }
    assert!(diff > 0, "nothing changed");
    assert!(diff <= max_tokens, "{diff} tokens changed, at most {max_tokens} expected");
}

fn byte_diff(a: &[u8], b: &[u8]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x != y).count()
}

fn f32_round(p: &[[f64; 3]]) -> Vec<[f64; 3]> {
    p.iter().map(|q| q.map(|c| c as f32 as f64)).collect()
}

// ---------- converters used to exercise the PLY / OFF / STL paths on real meshes ----------

/// PLY with a normal, a colour and a custom value around x/y/z, faces with a trailing property.
fn to_ply(m: &RawMesh, encoding: &str, coord_type: &str) -> Vec<u8> {
    let mut b = Vec::new();
    write!(
        b,
        "ply\nformat {encoding} 1.0\ncomment converted by meshmark tests\nelement vertex {}\n\
         property float nx\nproperty {coord_type} x\nproperty uchar red\nproperty {coord_type} y\n\
         property {coord_type} z\nproperty int custom\nelement face {}\n\
         property list uchar uint vertex_indices\nproperty short tag\nend_header\n",
        m.positions.len(),
        m.triangles.len()
    )
    .unwrap();
    let big = encoding == "binary_big_endian";
    let put = |b: &mut Vec<u8>, le: &[u8]| {
        if big {
            b.extend(le.iter().rev());
        } else {
            b.extend(le);
        }
    };
    let coord = |b: &mut Vec<u8>, c: f64| {
        if coord_type == "double" {
            put(b, &c.to_le_bytes());
        } else {
            put(b, &(c as f32).to_le_bytes());
        }
    };
    for (i, p) in m.positions.iter().enumerate() {
        if encoding == "ascii" {
            writeln!(b, "0.5 {} {} {} {} {}", p[0], i % 256, p[1], p[2], -(i as i64)).unwrap();
        } else {
            put(&mut b, &0.5f32.to_le_bytes());
            coord(&mut b, p[0]);
            b.push((i % 256) as u8);
            coord(&mut b, p[1]);
            coord(&mut b, p[2]);
            put(&mut b, &(-(i as i32)).to_le_bytes());
        }
    }
    for (i, t) in m.triangles.iter().enumerate() {
        if encoding == "ascii" {
            writeln!(b, "3 {} {} {} {}", t[0], t[1], t[2], i % 7).unwrap();
        } else {
            b.push(3);
            for &v in t {
                put(&mut b, &v.to_le_bytes());
            }
            put(&mut b, &((i % 7) as i16).to_le_bytes());
        }
    }
    b
}

fn to_off(m: &RawMesh) -> Vec<u8> {
    let mut b = Vec::new();
    writeln!(b, "OFF\n# converted\n{} {} 0", m.positions.len(), m.triangles.len()).unwrap();
    for p in &m.positions {
        writeln!(b, "{} {} {}", p[0], p[1], p[2]).unwrap();
    }
    for t in &m.triangles {
        writeln!(b, "3 {} {} {}", t[0], t[1], t[2]).unwrap();
    }
    b
}

fn to_stl_ascii(m: &RawMesh) -> Vec<u8> {
    let mut b = Vec::new();
    writeln!(b, "solid converted").unwrap();
    for t in &m.triangles {
        writeln!(b, "  facet normal 0 0 0\n    outer loop").unwrap();
        for &v in t {
            let p = m.positions[v as usize];
            writeln!(b, "      vertex {:e} {:e} {:e}", p[0], p[1], p[2]).unwrap();
        }
        writeln!(b, "    endloop\n  endfacet").unwrap();
    }
    writeln!(b, "endsolid converted").unwrap();
    b
}

fn to_stl_binary(m: &RawMesh) -> Vec<u8> {
    let mut b = b"solid looks like text but is binary".to_vec();
    b.resize(80, b' ');
    b.extend((m.triangles.len() as u32).to_le_bytes());
    for (i, t) in m.triangles.iter().enumerate() {
        b.extend([0u8; 12]);
        for &v in t {
            for c in m.positions[v as usize] {
                b.extend((c as f32).to_le_bytes());
            }
        }
        b.extend((i as u16).to_le_bytes());
    }
    b
}

/// STL lists every facet's corners: the mesh a converter's output should read back as.
fn unwelded(m: &RawMesh, f32s: bool) -> RawMesh {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    for t in &m.triangles {
        let i = positions.len() as u32;
        for &v in t {
            let p = m.positions[v as usize];
            positions.push(if f32s { p.map(|c| c as f32 as f64) } else { p });
        }
        triangles.push([i, i + 1, i + 2]);
    }
    RawMesh { positions, triangles }
}

/// Reads, checks byte-identical round trip, perturbs, checks the re-read positions and what
/// changed. `exact`: the format stores f64 (text or double); otherwise f32.
fn round_trip(name: &str, bytes: &[u8], exact: bool, binary: bool) -> Document {
    let doc = read(name, bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
    let m = doc.mesh();
    assert_eq!(doc.write(&m.positions).unwrap(), bytes, "{name}: round trip");
    let (moved, changed) = perturb(&m.positions, 7, 42);
    let out = doc.write(&moved).unwrap();
    let again = read(name, &out).unwrap_or_else(|e| panic!("{name} after write: {e}"));
    assert_eq!(again.kind(), doc.kind());
    assert_eq!(again.mesh().triangles, m.triangles, "{name}: faces changed");
    let want = if exact { moved.clone() } else { f32_round(&moved) };
    assert_eq!(again.mesh().positions, want, "{name}: positions not as written");
    if binary {
        let per = if exact { 8 } else { 4 };
        let stl_normals = if doc.kind() == FormatKind::Stl { 12 * changed } else { 0 };
        let d = byte_diff(bytes, &out);
        assert!(d > 0 && d <= changed * per + stl_normals, "{name}: {d} bytes changed");
    } else {
        let stl_normals = if doc.kind() == FormatKind::Stl { changed } else { 0 };
        only_numbers_changed(bytes, &out, changed + stl_normals);
    }
    doc
}

#[test]
fn fixtures_round_trip() {
    for (name, bytes) in format_fixtures() {
        let binary = name.contains("_le") || name.contains("_be") || name.contains("binary");
        let exact = !binary;
        let doc = if name.ends_with("le.ply") || name.ends_with("be.ply") {
            // x is double, y and z are float: check the round trip by hand.
            let doc = read(&name, &bytes).unwrap();
            assert_eq!(doc.write(&doc.mesh().positions).unwrap(), bytes);
            let (moved, _) = perturb(&doc.mesh().positions, 1, 3);
            let out = doc.write(&moved).unwrap();
            let again = read(&name, &out).unwrap();
            for (a, b) in again.mesh().positions.iter().zip(&moved) {
                assert_eq!(a[0], b[0]);
                assert_eq!(a[1], b[1] as f32 as f64);
                assert_eq!(a[2], b[2] as f32 as f64);
            }
            let d = byte_diff(&bytes, &out);
            assert!(d > 0 && d <= 8 * 16, "{name}: {d} bytes changed");
            doc
        } else {
            round_trip(&name, &bytes, exact, binary)
        };
        let m = doc.mesh();
        assert_eq!(m.positions.len(), if doc.kind() == FormatKind::Stl { 36 } else { 8 }, "{name}");
        assert_eq!(m.triangles.len(), 12, "{name}");
        // Every fixture is the unit cube (the binary PLYs are shifted by 0.1, 0.2, 0.3).
        let shift = if binary && doc.kind() == FormatKind::Ply { [0.1, 0.2, 0.3] } else { [0.0; 3] };
        for p in &m.positions {
            for k in 0..3 {
                let c = p[k] - shift[k];
                assert!(c.abs() < 1e-6 || (c - 1.0).abs() < 1e-6, "{name}: {p:?}");
            }
        }
        // With names that say nothing, the content decides.
        assert_eq!(detect("upload", &bytes).unwrap(), doc.kind(), "{name}");
        assert_eq!(detect("upload.bin", &bytes).unwrap(), doc.kind(), "{name}");
    }
}

#[test]
fn obj_fixture_features() {
    let bytes = load("formats", "cube_features.obj");
    let doc = read("cube_features.obj", &bytes).unwrap();
    let m = doc.mesh();
    assert_eq!(m.positions[2], [1.0, 1.0, 0.0]);
    assert_eq!(m.positions[5], [1.0, 0.0, 1.0]);
    assert_eq!(m.triangles[2], [4, 5, 6]); // -4 -3 -2 -1 after 8 vertices
    assert_eq!(m.triangles[6], [1, 2, 6]); // the continued face
    let crlf = load("formats", "cube_crlf.obj");
    assert_eq!(read("x.obj", &crlf).unwrap().mesh(), m);
}

#[test]
fn real_meshes_round_trip_in_every_format() {
    let expected = [
        ("cow.obj", 2903, 5804),
        ("fandisk.obj", 6475, 12946),
        ("spot.obj", 2930, 5856),
        ("stanford-bunny.obj", 35947, 69451),
        ("teapot.obj", 3644, 6320),
    ];
    for (name, bytes) in real_meshes() {
        let doc = round_trip(&name, &bytes, true, false);
        let m = doc.mesh().clone();
        if let Some(&(_, v, f)) = expected.iter().find(|e| e.0 == name) {
            assert_eq!((m.positions.len(), m.triangles.len()), (v, f), "{name}");
        }
        // OBJ lines other than `v` are untouched, and `v` lines keep their text layout.
        let (moved, _) = perturb(&m.positions, 3, 9);
        let out = doc.write(&moved).unwrap();
        let (la, lb): (Vec<&[u8]>, Vec<&[u8]>) =
            (bytes.split(|&c| c == b'\n').collect(), out.split(|&c| c == b'\n').collect());
        assert_eq!(la.len(), lb.len());
        for (a, b) in la.iter().zip(&lb) {
            if !a.starts_with(b"v ") {
                assert_eq!(a, b);
            }
        }

        let ascii = to_ply(&m, "ascii", "float");
        round_trip(&format!("{name}.ply"), &ascii, true, false);
        let dbl = to_ply(&m, "binary_little_endian", "double");
        let d = round_trip(&format!("{name}.ply"), &dbl, true, true);
        assert_eq!(d.mesh(), &m);
        let be = to_ply(&m, "binary_big_endian", "float");
        let d = round_trip(&format!("{name}.ply"), &be, false, true);
        assert_eq!(d.mesh().positions, f32_round(&m.positions));
        let le = to_ply(&m, "binary_little_endian", "float32");
        round_trip(&format!("{name}.ply"), &le, false, true);

        let off = to_off(&m);
        let d = round_trip(&format!("{name}.off"), &off, true, false);
        assert_eq!(d.mesh(), &m);

        let stl = to_stl_ascii(&m);
        let d = round_trip(&format!("{name}.stl"), &stl, true, false);
        assert_eq!(d.mesh(), &unwelded(&m, false));
        let stl = to_stl_binary(&m);
        let d = round_trip(&format!("{name}.stl"), &stl, false, true);
        assert_eq!(d.mesh(), &unwelded(&m, true));
    }
}

#[test]
fn stl_normals_are_recomputed_for_moved_facets() {
    let bytes = load("formats", "cube_ascii.stl");
    let doc = read("c.stl", &bytes).unwrap();
    let mut p = doc.mesh().positions.clone();
    // Rotate the cube about x: every facet moves, so every normal is recomputed.
    for q in p.iter_mut() {
        let (y, z) = (q[1], q[2]);
        q[1] = y * 0.8 - z * 0.6;
        q[2] = y * 0.6 + z * 0.8;
    }
    let out = doc.write(&p).unwrap();
    let text = String::from_utf8(out.clone()).unwrap();
    // First facet lies in z = 0 with normal -z; rotated about x its normal is (0, 0.6, -0.8).
    let first = text.lines().nth(1).unwrap();
    let n: Vec<f64> = first.split_whitespace().collect::<Vec<_>>()[2..].iter().map(|t| t.parse().unwrap()).collect();
    assert!((n[0]).abs() < 1e-6 && (n[1] - 0.6).abs() < 1e-6 && (n[2] + 0.8).abs() < 1e-6, "{first}");
    let bin = load("formats", "cube_binary_solid_header.stl");
    let doc = read("c.stl", &bin).unwrap();
    let out = doc.write(&p).unwrap();
    let n: Vec<f32> = (0..3).map(|k| f32::from_le_bytes(out[84 + 4 * k..88 + 4 * k].try_into().unwrap())).collect();
    assert!(n[0].abs() < 1e-6 && (n[1] - 0.6).abs() < 1e-6 && (n[2] + 0.8).abs() < 1e-6, "{n:?}");
    assert_eq!(&out[..84], &bin[..84]);
}

#[test]
fn bunny_parses_fast() {
    let bytes = load("meshes", "stanford-bunny.obj");
    let mut best = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let doc = read("stanford-bunny.obj", &bytes).unwrap();
        best = best.min(t.elapsed().as_secs_f64());
        assert_eq!(doc.mesh().positions.len(), 35947);
    }
    eprintln!("bunny OBJ parse: {:.1} ms", best * 1e3);
    assert!(best < 0.1, "bunny parse took {:.1} ms", best * 1e3);
}

#[test]
fn detection() {
    let ply = load("formats", "cube_ascii.ply");
    assert_eq!(detect("A.PLY", b"").unwrap(), FormatKind::Ply);
    assert_eq!(detect("a.Obj", b"").unwrap(), FormatKind::Obj);
    assert_eq!(detect("dir.v2/mesh", &ply).unwrap(), FormatKind::Ply);
    assert_eq!(detect("x", b"# hi\n\nv 1 2 3\n").unwrap(), FormatKind::Obj);
    assert_eq!(detect("x", b"  OFF\n").unwrap(), FormatKind::Off);
    assert_eq!(detect("x", b"# mac\rOFF\r").unwrap(), FormatKind::Off);
    assert_eq!(detect("x", b"# mac\rv 1 2 3\r").unwrap(), FormatKind::Obj);
    assert_eq!(detect("x", b"solid a\nendsolid a\n").unwrap(), FormatKind::Stl);
    assert_eq!(detect("x.GLB", b"").unwrap(), FormatKind::Glb);
    assert_eq!(detect("x", b"glTF\x02\0\0\0").unwrap(), FormatKind::Glb);
    assert_eq!(detect("x", b"\xEF\xBB\xBF {\"asset\": {}}").unwrap(), FormatKind::Gltf);
    let e = detect("x.fbx", b"Kaydara FBX Binary").unwrap_err();
    assert!(matches!(e, MeshmarkError::UnknownFormat { .. }));
    assert!(e.to_string().contains(".fbx"), "{e}");
    let e = detect("x", b"").unwrap_err();
    assert!(e.to_string().contains("empty"), "{e}");
    let e = detect("x", b"hello world").unwrap_err();
    assert!(e.to_string().contains("not recognised"), "{e}");
}

#[test]
fn empty_and_wrong_magic() {
    for name in ["a.obj", "a.ply", "a.off", "a.stl"] {
        let e = read(name, b"").unwrap_err();
        assert!(matches!(e, MeshmarkError::Parse { .. }), "{name}: {e}");
        assert!(e.to_string().contains("empty"), "{name}: {e}");
    }
    let e = read("a.ply", b"PLY\nformat ascii 1.0\n").unwrap_err();
    assert!(e.to_string().contains("wrong magic"), "{e}");
    let e = read("a.off", b"OFX\n").unwrap_err();
    assert!(e.to_string().contains("wrong magic"), "{e}");
    let e = read("a.stl", b"not an stl").unwrap_err();
    assert!(e.to_string().contains("wrong magic"), "{e}");
    let e = read("a.stl", b"\0\0binary junk").unwrap_err();
    assert!(e.to_string().contains("84-byte header"), "{e}");
    let e = read("a.obj", b"\x00\x01\x02").unwrap_err();
    assert!(e.to_string().contains("no vertices"), "{e}");
}

/// What an error must be: its variant code and a piece of its message.
fn expect_err(name: &str, bytes: &[u8], code: &str, text: &str) {
    let t = Instant::now();
    let e = match read(name, bytes) {
        Ok(_) => panic!("{name}: {:?} read as valid", String::from_utf8_lossy(bytes)),
        Err(e) => e,
    };
    assert!(t.elapsed().as_secs_f64() < 0.1, "{name}: slow error");
    assert_eq!(e.code(), code, "{name}: {e}");
    assert!(e.to_string().contains(text), "{name}: '{e}' lacks '{text}'");
}

#[test]
fn malformed_inputs_give_the_right_error() {
    let tri_obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let ply_head = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
                    property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    let ply = |body: &str| format!("{ply_head}{body}").into_bytes();
    let off = |body: &str| format!("OFF\n3 1 0\n{body}").into_bytes();
    let stl = |v: &str| {
        format!(
            "solid s\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n{v}\nendloop\nendfacet\nendsolid s\n"
        )
        .into_bytes()
    };
    let bin_le = load("formats", "cube_le.ply");
    let bin_stl = load("formats", "cube_binary_solid_header.stl");
    let mut bin_stl_nan = bin_stl.clone();
    bin_stl_nan[84 + 50 * 3 + 12 + 4..84 + 50 * 3 + 12 + 8].copy_from_slice(&f32::INFINITY.to_le_bytes());
    let mut bin_ply_nan = bin_le.clone();
    let body = bin_le.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
    bin_ply_nan[body..body + 8].copy_from_slice(&f64::NAN.to_le_bytes());
    let cases: Vec<(&str, Vec<u8>, &str, &str)> = vec![
        // empty
        ("e.obj", vec![], "PARSE", "empty"),
        ("e.ply", vec![], "PARSE", "empty"),
        ("e.off", vec![], "PARSE", "empty"),
        ("e.stl", vec![], "PARSE", "empty"),
        ("e.obj", b"\n \r\n".to_vec(), "PARSE", "empty"),
        ("e.off", b"# only a comment\n".to_vec(), "PARSE", "empty"),
        // truncated
        ("t.obj", b"v 0 0 0\nv 1 0".to_vec(), "PARSE", "line 2: a vertex needs 3 coordinates"),
        ("t.ply", ply_head.as_bytes()[..60].to_vec(), "PARSE", "end_header"),
        ("t.ply", ply("0 0 0\n1 0 0\n0 1 0\n3 0 1"), "PARSE", "line 13: truncated"),
        (
            "t.ply",
            ply("0 0 0\n1 0 0\n0 1 0\n3 0   1  "),
            "PARSE",
            "line 13: truncated: the file ends inside 'face' 1 of 1",
        ),
        ("t.ply", bin_le[..body + 100].to_vec(), "COUNT_TOO_LARGE", "8 vertices"),
        ("t.off", off("0.000 0.000 0.000\n1.000 0.000 0.000\n"), "PARSE", "line 5: truncated"),
        ("t.stl", stl("vertex 0 1")[..70].to_vec(), "PARSE", "truncated"),
        ("t.stl", bin_stl[..bin_stl.len() - 10].to_vec(), "COUNT_TOO_LARGE", "12 triangles"),
        ("t.stl", bin_stl[..60].to_vec(), "PARSE", "line 1: truncated"),
        // wrong magic
        ("m.ply", b"PLY\nformat ascii 1.0\n".to_vec(), "PARSE", "wrong magic"),
        ("m.off", b"OBJ\n3 1 0\n".to_vec(), "PARSE", "wrong magic"),
        ("m.stl", b"hello, world".to_vec(), "PARSE", "wrong magic"),
        ("m.obj", b"<html>not a mesh</html>\n".to_vec(), "PARSE", "no vertices"),
        ("m", b"\x89PNG\r\n".to_vec(), "UNKNOWN_FORMAT", "not recognised"),
        ("m.glb", b"glTF".to_vec(), "PARSE", "truncated"),
        ("m.fbx", b"Kaydara".to_vec(), "UNKNOWN_FORMAT", ".fbx"),
        // bad number
        ("n.obj", b"v 0 0 0\nv 1,5 0 0\n".to_vec(), "PARSE", "line 2: bad coordinate '1,5'"),
        ("n.obj", format!("{tri_obj}f 1 2 x\n").into_bytes(), "PARSE", "line 5: bad face index 'x'"),
        ("n.ply", ply("0 0 0\n1 O 0\n0 1 0\n3 0 1 2\n"), "PARSE", "line 11: bad coordinate 'O'"),
        ("n.ply", ply("0 0 0\n1 0 0\n0 1 0\nthree 0 1 2\n"), "PARSE", "line 13: bad list count"),
        ("n.ply", ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 2.5\n"), "PARSE", "line 13: bad vertex index"),
        ("n.off", off("0 0 0\n1 0 0\n0 1 -\n3 0 1 2\n"), "PARSE", "line 5: bad coordinate '-'"),
        ("n.off", b"OFF\nthree 1 0\n".to_vec(), "PARSE", "line 2: bad vertex count"),
        ("n.stl", stl("vertex 0 1 0x"), "PARSE", "line 6: bad vertex coordinate '0x'"),
        // index out of range
        ("i.obj", format!("{tri_obj}f 1 2 4\n").into_bytes(), "INDEX_OUT_OF_RANGE", "face 2 refers to vertex 4"),
        ("i.obj", format!("{tri_obj}f 1 2 -4\n").into_bytes(), "INDEX_OUT_OF_RANGE", "vertex -4"),
        ("i.obj", format!("{tri_obj}f 1 2 99999999999\n").into_bytes(), "INDEX_OUT_OF_RANGE", "99999999999"),
        ("i.ply", ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n"), "INDEX_OUT_OF_RANGE", "vertex 3"),
        ("i.ply", ply("0 0 0\n1 0 0\n0 1 0\n3 0 1 -1\n"), "INDEX_OUT_OF_RANGE", "vertex -1"),
        ("i.off", off("0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"), "INDEX_OUT_OF_RANGE", "vertex 7"),
        // NaN / Inf
        ("f.obj", b"v 0 0 0\nv 1 0 0\nv 0 NaN 0\n".to_vec(), "NON_FINITE", "vertex 3"),
        ("f.obj", b"v 1e999 0 0\n".to_vec(), "NON_FINITE", "vertex 1"),
        ("f.ply", ply("0 0 0\n1 0 inf\n0 1 0\n3 0 1 2\n"), "NON_FINITE", "vertex 2"),
        ("f.ply", bin_ply_nan, "NON_FINITE", "vertex 1"),
        ("f.off", off("0 0 0\n-inf 0 0\n0 1 0\n3 0 1 2\n"), "NON_FINITE", "vertex 2"),
        ("f.stl", stl("vertex nan 1 0"), "NON_FINITE", "vertex 3"),
        ("f.stl", bin_stl_nan, "NON_FINITE", "vertex 10"),
        // counts that cannot fit
        (
            "c.ply",
            format!("{}0 0 0\n", ply_head.replace("vertex 3", "vertex 2147483648")).into_bytes(),
            "COUNT_TOO_LARGE",
            "2147483648 vertices",
        ),
        (
            "c.ply",
            ply_head.replace("vertex 3", "vertex 99999999999999999999").into_bytes(),
            "PARSE",
            "line 3: bad element count",
        ),
        ("c.off", b"OFF\n2147483648 1 0\n0 0 0\n".to_vec(), "COUNT_TOO_LARGE", "2147483648 vertices"),
        ("c.off", b"OFF\n3 99999999999999999999 0\n".to_vec(), "PARSE", "line 2: bad face count"),
        (
            "c.stl",
            {
                let mut b = bin_stl.clone();
                b[80..84].copy_from_slice(&0x8000_0000u32.to_le_bytes());
                b
            },
            "COUNT_TOO_LARGE",
            "2147483648 triangles",
        ),
    ];
    for (name, bytes, code, text) in cases {
        expect_err(name, &bytes, code, text);
    }
}

#[test]
fn truncation_of_every_fixture_is_an_error_or_a_prefix() {
    // Cutting a file anywhere must give a clear error (or, for text, a shorter valid mesh),
    // never a panic, and quickly.
    for (name, bytes) in format_fixtures() {
        let t = Instant::now();
        for cut in 0..bytes.len() {
            match read(&name, &bytes[..cut]) {
                Ok(doc) => {
                    let m = doc.mesh();
                    assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.positions.len()));
                    assert_eq!(doc.write(&m.positions).unwrap(), &bytes[..cut]);
                }
                Err(e) => {
                    assert!(!e.to_string().is_empty());
                }
            }
        }
        // Binary formats cannot lose bytes silently.
        if name.ends_with("le.ply") || name.ends_with("be.ply") || name.ends_with("header.stl") {
            let (body, end) = if name.ends_with(".stl") {
                (84, bytes.len())
            } else {
                let at = bytes.windows(11).position(|w| w == b"end_header\n").unwrap();
                (at + 11, bytes.len() - 19)
            };
            for cut in body..end {
                let r = read(&name, &bytes[..cut]);
                if name.ends_with(".stl") {
                    assert!(matches!(r, Err(MeshmarkError::CountTooLarge { .. })), "{name} {cut}");
                } else if let Err(e) = r {
                    assert!(
                        e.to_string().contains("byte offset") || matches!(e, MeshmarkError::CountTooLarge { .. }),
                        "{e}"
                    );
                } else {
                    panic!("{name}: cut at {cut} read as valid");
                }
            }
        }
        assert!(t.elapsed().as_secs_f64() < 2.0, "{name}: slow");
    }
}

#[test]
fn huge_declared_counts_fail_fast() {
    let t = Instant::now();
    let cases: Vec<(&str, Vec<u8>)> = vec![
        (
            "a.ply",
            b"ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\n\
              property float y\nproperty float z\nend_header\n"
                .to_vec(),
        ),
        (
            "a.ply",
            b"ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\n\
              property float y\nproperty float z\nend_header\n0 0 0\n"
                .to_vec(),
        ),
        (
            "a.ply",
            b"ply\nformat binary_big_endian 1.0\nelement vertex 1\nproperty float x\n\
              property float y\nproperty float z\nelement blob 4000000000000\nproperty double d\n\
              end_header\n"
                .to_vec(),
        ),
        ("a.off", b"OFF\n4294967296 4294967296 0\n0 0 0\n".to_vec()),
        ("a.off", b"OFF\n3 18446744073709551615 0\n0 0 0\n1 0 0\n0 1 0\n".to_vec()),
        ("a.stl", {
            let mut b = vec![b' '; 80];
            b.extend(u32::MAX.to_le_bytes());
            b.extend([0u8; 100]);
            b
        }),
    ];
    for (name, bytes) in cases {
        let e = read(name, &bytes).unwrap_err();
        assert!(
            matches!(e, MeshmarkError::CountTooLarge { .. }),
            "{name} {:?}: {e}",
            String::from_utf8_lossy(&bytes[..40])
        );
    }
    // An element with no properties claims nothing and costs no time.
    let src = b"ply\nformat ascii 1.0\nelement nothing 18446744073709551615\nelement vertex 3\n\
        property float x\nproperty float y\nproperty float z\nelement face 1\n\
        property list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_eq!(read("a.ply", src).unwrap().mesh().triangles, vec![[0, 1, 2]]);
    // A list count larger than the file.
    let src = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
        property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n\
        0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n";
    assert!(read("a.ply", src).unwrap_err().to_string().contains("truncated: a list of 4000000000 items"));
    assert!(t.elapsed().as_secs_f64() < 0.5);
}

#[test]
fn write_rejects_bad_positions() {
    let bytes = load("formats", "cube.off");
    let doc = read("c.off", &bytes).unwrap();
    let mut p = doc.mesh().positions.clone();
    assert!(matches!(doc.write(&p[1..]).unwrap_err(), MeshmarkError::InvalidArgument(_)));
    p[5][1] = f64::NAN;
    assert_eq!(doc.write(&p).unwrap_err(), MeshmarkError::NonFinite { vertex: 5 });
}

#[test]
fn ply_integer_coordinates_stay_integers() {
    let src = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty short x\nproperty short y\n\
        property short z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\
        0 0 0\n10 0 0\n0 10 0\n3 0 1 2\n";
    let doc = read("i.ply", src).unwrap();
    let mut p = doc.mesh().positions.clone();
    p[1][0] = 12.4;
    let out = doc.write(&p).unwrap();
    assert!(String::from_utf8(out).unwrap().contains("\n12 0 0\n"));
}

#[test]
fn obj_numbers_keep_full_precision() {
    // Moving a vertex by 1e-12 of its size must survive the text.
    let src = b"v 0.037830 0.127940 0.004475\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let doc = read("p.obj", src).unwrap();
    let mut p = doc.mesh().positions.clone();
    p[0][0] += 1e-14;
    p[0][2] = -1.0 / 3.0;
    let out = doc.write(&p).unwrap();
    let again = read("p.obj", &out).unwrap();
    assert_eq!(again.mesh().positions, p);
    assert!(out.starts_with(b"v 0.03783000000001 0.127940 -0.3333333333333333\n"));
}

// ---------------------------------- fuzzing ----------------------------------

mod alloc_count {
    //! A global allocator that counts, per thread, the bytes live and their peak, so the fuzz
    //! test can assert that no input makes a reader allocate out of proportion to its size.
    use std::alloc::{GlobalAlloc, Layout, System};
    use std::cell::Cell;

    pub struct Counting;

    thread_local! {
        static LIVE: Cell<isize> = const { Cell::new(0) };
        static PEAK: Cell<isize> = const { Cell::new(0) };
    }

    fn track(delta: isize) {
        let _ = LIVE.try_with(|l| {
            let v = l.get() + delta;
            l.set(v);
            let _ = PEAK.try_with(|p| {
                if v > p.get() {
                    p.set(v)
                }
            });
        });
    }

    // SAFETY: every call forwards to the system allocator unchanged; only counters are added.
    unsafe impl GlobalAlloc for Counting {
        unsafe fn alloc(&self, l: Layout) -> *mut u8 {
            let p = System.alloc(l);
            if !p.is_null() {
                track(l.size() as isize);
            }
            p
        }
        unsafe fn alloc_zeroed(&self, l: Layout) -> *mut u8 {
            let p = System.alloc_zeroed(l);
            if !p.is_null() {
                track(l.size() as isize);
            }
            p
        }
        unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
            System.dealloc(p, l);
            track(-(l.size() as isize));
        }
        unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
            let q = System.realloc(p, l, new);
            if !q.is_null() {
                track(new as isize - l.size() as isize);
            }
            q
        }
    }

    /// Starts a measurement: the peak is reset to what is live now.
    pub fn start() -> isize {
        let live = LIVE.with(|l| l.get());
        PEAK.with(|p| p.set(live));
        live
    }

    /// Peak bytes above `base` since `start`.
    pub fn peak_since(base: isize) -> usize {
        (PEAK.with(|p| p.get()) - base).max(0) as usize
    }
}

#[global_allocator]
static ALLOC: alloc_count::Counting = alloc_count::Counting;

const INTERESTING: [&[u8]; 16] = [
    b"0",
    b"-1",
    b"4294967295",
    b"2147483648",
    b"18446744073709551616",
    b"nan",
    b"inf",
    b"1e999",
    b"-0",
    b"\\\n",
    b"\r\n",
    b"#",
    b"/",
    b"//",
    b" ",
    b"end_header\n",
];

fn mutate(rng: &mut Rng, seed: &[u8], other: &[u8]) -> Vec<u8> {
    let mut b = seed.to_vec();
    let rounds = 1 + rng.below(4);
    for _ in 0..rounds {
        let len = b.len();
        match rng.below(10) {
            0 if len > 0 => {
                let i = rng.below(len);
                b[i] ^= 1 << rng.below(8);
            }
            1 if len > 0 => {
                let i = rng.below(len);
                b[i] = rng.next() as u8;
            }
            2 => {
                let i = rng.below(len + 1);
                let s = INTERESTING[rng.below(INTERESTING.len())];
                b.splice(i..i, s.iter().copied());
            }
            3 if len > 0 => {
                let i = rng.below(len);
                let n = rng.below(len - i).min(64) + 1;
                b.drain(i..(i + n).min(len));
            }
            4 if len > 0 => {
                // Replace a number token with an interesting one.
                let i = rng.below(len);
                let s = (i..len).find(|&k| b[k].is_ascii_digit());
                if let Some(s) = s {
                    let e = (s..len).find(|&k| !b[k].is_ascii_digit() && b[k] != b'.').unwrap_or(len);
                    let rep = INTERESTING[rng.below(9)];
                    b.splice(s..e, rep.iter().copied());
                }
            }
            5 if len >= 4 => {
                // Overwrite 4 bytes with an interesting binary integer.
                let i = rng.below(len - 3);
                let v: u32 = [0, 1, 3, 255, 0x7fff_ffff, 0x8000_0000, u32::MAX][rng.below(7)];
                b[i..i + 4].copy_from_slice(&v.to_le_bytes());
            }
            6 => b.truncate(rng.below(len + 1)),
            7 if len > 0 => {
                // Duplicate a slice.
                let i = rng.below(len);
                let n = rng.below(len - i).min(128) + 1;
                let piece = b[i..i + n].to_vec();
                let at = rng.below(b.len() + 1);
                b.splice(at..at, piece);
            }
            8 if !other.is_empty() => {
                // Splice in part of another seed.
                let i = rng.below(other.len());
                let n = rng.below(other.len() - i).min(256) + 1;
                let at = rng.below(len + 1);
                b.splice(at..at, other[i..i + n].iter().copied());
            }
            _ => {
                let i = rng.below(len + 1);
                b.insert(i, [b'\n', b' ', b'-', b'.', b'e', b'0', 0, 0xff][rng.below(8)]);
            }
        }
    }
    b
}

/// Checks one input: no panic (the test harness would report it), bounded allocation,
/// consistent mesh, identical round trip, and a write of moved positions that reads back.
fn check_input(name: &str, data: &[u8], max_ratio: &mut f64) -> bool {
    let base = alloc_count::start();
    let r = read(name, data);
    let peak = alloc_count::peak_since(base);
    let ratio = peak as f64 / (data.len() as f64 + 1.0);
    if peak > 4096 {
        *max_ratio = max_ratio.max(ratio);
    }
    assert!(peak <= 96 * data.len() + (64 << 10), "{name}: {peak} bytes allocated for a {}-byte input", data.len());
    let Ok(doc) = r else { return false };
    let m = doc.mesh();
    let n = m.positions.len();
    assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
    assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
    assert_eq!(doc.write(&m.positions).unwrap(), data, "{name}: round trip");
    let (moved, _) = perturb(&m.positions, 2, data.len() as u64);
    let out = doc.write(&moved).unwrap();
    // The written file is re-read as the kind it was read as: detection by content is a guess
    // that a changed coordinate may sway (a NUL-laden text whose new length is 84 + 50·n).
    let again_name = format!("again.{}", doc.kind().extension());
    match read(&again_name, &out) {
        Ok(again) => {
            assert_eq!(again.mesh().triangles, m.triangles, "{name}");
            assert_eq!(again.mesh().positions.len(), n, "{name}");
        }
        Err(e) => panic!("{name}: written file does not read back: {e}"),
    }
    true
}

/// A mutated GLB usually fails its first length check; half the time, make the header's total
/// length and the JSON chunk's length agree with the bytes again, so mutations reach the JSON
/// and the accessors behind it.
fn fix_glb_lengths(rng: &mut Rng, b: &mut [u8]) {
    if b.len() < 20 || &b[..4] != b"glTF" || rng.below(2) == 0 {
        return;
    }
    let n = b.len() as u32;
    b[8..12].copy_from_slice(&n.to_le_bytes());
    if let Some(at) = b[20..].windows(4).position(|w| w == b"BIN\0") {
        let json_len = at.saturating_sub(4) as u32;
        b[12..16].copy_from_slice(&json_len.to_le_bytes());
        let bin_len_at = 20 + at - 4;
        if bin_len_at + 8 <= b.len() {
            let bin_len = (b.len() - bin_len_at - 8) as u32;
            b[bin_len_at..bin_len_at + 4].copy_from_slice(&bin_len.to_le_bytes());
        }
    } else {
        b[12..16].copy_from_slice(&(n - 20).to_le_bytes());
    }
}

fn fuzz_seeds() -> Vec<(String, Vec<u8>)> {
    let mut seeds = format_fixtures();
    // Small pieces of real meshes in every format: the first faces of the cow.
    let cow = read("cow.obj", &load("meshes", "cow.obj")).unwrap();
    let m = cow.mesh();
    let small = RawMesh {
        positions: m.positions[..60].to_vec(),
        triangles: m.triangles.iter().filter(|t| t.iter().all(|&i| i < 60)).copied().collect(),
    };
    seeds.push(("cow.ply".into(), to_ply(&small, "ascii", "float")));
    seeds.push(("cow.ply".into(), to_ply(&small, "binary_little_endian", "double")));
    seeds.push(("cow.ply".into(), to_ply(&small, "binary_big_endian", "float")));
    seeds.push(("cow.off".into(), to_off(&small)));
    seeds.push(("cow.stl".into(), to_stl_ascii(&small)));
    seeds.push(("cow.stl".into(), to_stl_binary(&small)));
    let obj: Vec<u8> = load("meshes", "spot.obj")[..4000].to_vec();
    seeds.push(("spot.obj".into(), obj));
    // glTF: the small cube fixtures and the real BoxTextured GLB.
    seeds.push(("cube.glb".into(), load("gltf", "cube.glb")));
    seeds.push(("cube_data_uri.gltf".into(), load("gltf", "cube_data_uri.gltf")));
    seeds.push(("BoxTextured.glb".into(), load("meshes", "BoxTextured.glb")));
    seeds
}

#[test]
fn fuzz_regressions() {
    // cargo-fuzz crash 04776a8b: an OBJ (by content) with NULs whose written length became
    // 84 + 50·0, so detection by content then said "binary STL". Written files are re-read by
    // their kind's extension; this one must still read as OBJ that way.
    let crash: &[u8] = b"# \xef\xbb\xbf wizh every/4/2\r\nf 1//1\r\n 0\0\0\0\0\r\ns off\r\nf\n00\r\n\
        v 1 0 1 1.0\rs off\r\nf\n /\"\0\0\0\0\0";
    let doc = read("", crash).unwrap();
    assert_eq!(doc.kind(), FormatKind::Obj);
    assert_eq!(doc.write(&doc.mesh().positions).unwrap(), crash);
    let mut max_ratio = 0.0;
    assert!(check_input("", crash, &mut max_ratio));
}

#[test]
fn fuzz_mutations_do_not_panic_or_blow_up() {
    // MESHMARK_FUZZ_SECS=N runs for N seconds instead of the default bounded count.
    let secs: Option<f64> = std::env::var("MESHMARK_FUZZ_SECS").ok().and_then(|s| s.parse().ok());
    let budget = secs.unwrap_or(5.0);
    let max_inputs = if secs.is_some() { usize::MAX } else { 200_000 };
    let seeds = fuzz_seeds();
    let names = ["", "x.obj", "x.ply", "x.off", "x.stl", "x.glb", "x.gltf"];
    let mut rng = Rng(0x5EED);
    let t = Instant::now();
    let mut count = 0usize;
    let mut ok = 0usize;
    let (mut gltf_count, mut gltf_ok) = (0usize, 0usize);
    let mut max_ratio = 0.0f64;
    while count < max_inputs && t.elapsed().as_secs_f64() < budget {
        let (seed_name, seed) = &seeds[rng.below(seeds.len())];
        let other = &seeds[rng.below(seeds.len())].1;
        let mut data = mutate(&mut rng, seed, other);
        fix_glb_lengths(&mut rng, &mut data);
        // Mostly the seed's own name; sometimes another or none, to exercise detection.
        let name = if rng.below(4) == 0 { names[rng.below(names.len())] } else { seed_name.as_str() };
        let gltf = seed_name.ends_with(".glb") || seed_name.ends_with(".gltf");
        if check_input(name, &data, &mut max_ratio) {
            ok += 1;
            gltf_ok += gltf as usize;
        }
        count += 1;
        gltf_count += gltf as usize;
    }
    eprintln!(
        "formats fuzz: {count} inputs in {:.2} s, {ok} parsed ({gltf_count} from glTF seeds, {gltf_ok} of them parsed), \
         peak allocation ≤ {max_ratio:.1}× input size",
        t.elapsed().as_secs_f64()
    );
    assert!(count >= 1000, "only {count} inputs ran");
}

#[test]
fn files_name_their_parts_obj_objects_and_groups_and_gltf_meshes() {
    let root = format!("{}/../tests/fixtures", env!("CARGO_MANIFEST_DIR"));
    let lantern = read("Lantern.glb", &std::fs::read(format!("{root}/assets/Lantern.glb")).unwrap()).unwrap();
    let names: Vec<&str> = lantern.parts().iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names.len(), 3, "{names:?}");
    let covered: usize = lantern.parts().iter().flat_map(|p| p.triangles.iter().map(|r| r.len())).sum();
    assert_eq!(covered, lantern.mesh().triangles.len());
    // One object, or none named: no parts.
    let duck = read("Duck.glb", &std::fs::read(format!("{root}/meshes/Duck.glb")).unwrap()).unwrap();
    assert!(duck.parts().is_empty());
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\ng a\nf 1 2 4\ng b\nf 1 3 4\ng a\nf 2 3 4\n";
    let doc = read("t.obj", obj.as_bytes()).unwrap();
    let parts: Vec<(&str, Vec<(usize, usize)>)> =
        doc.parts().iter().map(|p| (p.name.as_str(), p.triangles.iter().map(|r| (r.start, r.end)).collect())).collect();
    assert_eq!(parts, vec![("(unnamed)", vec![(0, 1)]), ("a", vec![(1, 2), (3, 4)]), ("b", vec![(2, 3)])]);
}

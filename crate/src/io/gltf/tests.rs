//! glTF tests: the GLB fixtures in tests/fixtures/meshes (identity writes, marked writes that
//! change only POSITION bytes and min/max, marks read back), and small files built here for
//! external buffers, data URIs, interleaving, sparse and quantized accessors, instancing,
//! strips and fans, and hostile input.

// Axis loops index several arrays at once (positions, bounds, bytes); iterators would hide that.
#![allow(clippy::needless_range_loop)]

use super::*;
use crate::error::MeshmarkError;
use crate::io::{self, FormatKind};
use crate::pipeline::{self, EmbedOptions, ExtractOptions};
use serde_json::{json, Value};

fn fixture(name: &str) -> Vec<u8> {
    let p = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes").join(name);
    std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn glb_fixtures() -> Vec<(String, Vec<u8>)> {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes");
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "glb"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    assert!(v.len() >= 3, "glb fixtures missing");
    v
}

/// The JSON text and BIN chunk of a GLB.
fn split_glb(b: &[u8]) -> (Value, Vec<u8>) {
    let g = container::parse_glb(b).unwrap();
    let json: Value = serde_json::from_slice(&b[g.json.start..g.json.end]).unwrap();
    (json, g.bin.map(|s| b[s.start..s.end].to_vec()).unwrap_or_default())
}

/// Byte ranges of every POSITION accessor's elements in buffer 0 (tight or strided).
fn position_ranges(json: &Value) -> Vec<(usize, usize, usize, usize)> {
    let mut accs: Vec<u64> = Vec::new();
    for m in json["meshes"].as_array().unwrap() {
        for p in m["primitives"].as_array().unwrap() {
            if let Some(a) = p["attributes"]["POSITION"].as_u64() {
                if !accs.contains(&a) {
                    accs.push(a);
                }
            }
        }
    }
    accs.iter()
        .map(|&a| {
            let acc = &json["accessors"][a as usize];
            let view = &json["bufferViews"][acc["bufferView"].as_u64().unwrap() as usize];
            let start = view["byteOffset"].as_u64().unwrap_or(0) + acc["byteOffset"].as_u64().unwrap_or(0);
            let stride = view["byteStride"].as_u64().unwrap_or(12);
            (start as usize, stride as usize, acc["count"].as_u64().unwrap() as usize, a as usize)
        })
        .collect()
}

fn strip_position_bounds(json: &mut Value) {
    for (_, _, _, a) in position_ranges(&json.clone()) {
        let acc = json["accessors"][a].as_object_mut().unwrap();
        acc.remove("min");
        acc.remove("max");
    }
}

/// Checks that `after` differs from `before` only in POSITION bytes and their min/max, and that
/// the new min/max are the data's.
fn only_positions_changed(before: &[u8], after: &[u8]) {
    let (mut jb, bb) = split_glb(before);
    let (mut ja, ba) = split_glb(after);
    assert_eq!(bb.len(), ba.len());
    let ranges = position_ranges(&ja);
    let mut in_pos = vec![false; bb.len()];
    for &(start, stride, count, a) in &ranges {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for i in 0..count {
            for c in 0..3 {
                let at = start + i * stride + 4 * c;
                in_pos[at..at + 4].iter_mut().for_each(|f| *f = true);
                let v = f32::from_le_bytes(ba[at..at + 4].try_into().unwrap()) as f64;
                lo[c] = lo[c].min(v);
                hi[c] = hi[c].max(v);
            }
        }
        let min: Vec<f64> = ja["accessors"][a]["min"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let max: Vec<f64> = ja["accessors"][a]["max"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(min, lo.to_vec(), "accessor {a} min");
        assert_eq!(max, hi.to_vec(), "accessor {a} max");
    }
    let outside = (0..bb.len()).filter(|&i| !in_pos[i] && bb[i] != ba[i]).count();
    assert_eq!(outside, 0, "bytes outside POSITION changed");
    assert_ne!(bb, ba, "no position moved");
    strip_position_bounds(&mut jb);
    strip_position_bounds(&mut ja);
    assert_eq!(jb, ja, "JSON other than POSITION min/max changed");
    // The raw JSON text too: only number tokens may differ.
    let g = container::parse_glb(before).unwrap();
    let h = container::parse_glb(after).unwrap();
    let strip_numbers = |t: &[u8]| -> Vec<u8> {
        t.iter().copied().filter(|c| !matches!(c, b'0'..=b'9' | b'.' | b'-' | b'e' | b'E' | b'+')).collect()
    };
    assert_eq!(strip_numbers(&before[g.json.start..g.json.end]), strip_numbers(&after[h.json.start..h.json.end]));
}

fn opts(message: &str) -> EmbedOptions {
    EmbedOptions { key: "gltf key".into(), message: message.into(), ..Default::default() }
}

fn xopts(message: &str, original: Option<(&str, &[u8])>) -> ExtractOptions {
    ExtractOptions {
        key: "gltf key".into(),
        original: original.map(|(n, b)| (n.to_string(), b.to_vec())),
        message: Some(message.into()),
        scheme: None,
    }
}

#[test]
fn fixtures_write_back_identically() {
    for (name, bytes) in glb_fixtures() {
        let doc = io::read(&name, &bytes).unwrap();
        assert_eq!(doc.kind(), FormatKind::Glb);
        assert_eq!(io::detect("", &bytes).unwrap(), FormatKind::Glb);
        assert_eq!(doc.write(&doc.mesh().positions).unwrap(), bytes, "{name}");
    }
}

#[test]
fn fixtures_marked_change_only_positions_and_read_back() {
    for (name, bytes) in glb_fixtures() {
        if name == "BoxTextured.glb" {
            continue; // too small; see box_textured_is_too_small
        }
        let (out, report) = pipeline::embed_file(&name, &bytes, &opts("glb-mark")).unwrap();
        assert_eq!(report.format, "GLB");
        assert!(report.warnings.is_empty(), "{:?}", report.warnings);
        only_positions_changed(&bytes, &out);
        let blind = pipeline::extract_file(&name, &out, &xopts("glb-mark", None)).unwrap();
        // The blind layer reads what the file holds exactly as it reads the positions in memory
        // (the write loses nothing it needs) ...
        let doc = io::read(&name, &bytes).unwrap();
        let (moved, _) = pipeline::embed_mesh(doc.mesh(), &opts("glb-mark")).unwrap();
        let in_memory = crate::mesh::RawMesh { positions: moved, triangles: doc.mesh().triangles.clone() };
        let direct = pipeline::extract_mesh(&in_memory, None, &xopts("glb-mark", None)).unwrap();
        assert_eq!(blind.bit_errors, direct.bit_errors, "{name}: the file reads differently from memory");
        // ... and on the Duck, one connected surface, it reads the mark exactly. (The truck's
        // 1,488 welded vertices in many small parts are beyond the blind layer: 41 bits wrong
        // even in memory; the informed reading below is exact.)
        if name == "Duck.glb" {
            assert_eq!((blind.message.as_deref(), blind.bit_errors), (Some("glb-mark"), Some(0)), "{name} blind");
            assert!(blind.detected, "{name}");
        }
        let informed = pipeline::extract_file(&name, &out, &xopts("glb-mark", Some((&name, &bytes)))).unwrap();
        assert_eq!(informed.bit_errors, Some(0), "{name} informed");
        assert!(informed.detected, "{name}");
    }
}

#[test]
fn box_textured_is_too_small() {
    let e = pipeline::embed_file("BoxTextured.glb", &fixture("BoxTextured.glb"), &opts("x")).unwrap_err();
    assert_eq!(e.code(), "TOO_SMALL", "{e}");
    let text = e.to_string();
    assert!(text.contains("too small to carry a 64-bit mark (it could carry 0 bits)"), "{text}");
}

/// A bumpy torus: a closed surface big enough to carry 64 bits.
fn torus(n: usize, m: usize) -> (Vec<[f32; 3]>, Vec<u32>) {
    let mut p = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (u, v) = (i as f64 / n as f64 * std::f64::consts::TAU, j as f64 / m as f64 * std::f64::consts::TAU);
            // Bumps that break every symmetry of the torus, so registration has one answer.
            let r =
                0.4 + 0.03 * (3.0 * u).sin() * (5.0 * v).cos() + 0.06 * (u - 0.7).cos() + 0.02 * (v + 2.0 * u).sin();
            p.push([
                ((1.0 + r * v.cos()) * u.cos()) as f32,
                ((1.0 + r * v.cos()) * u.sin()) as f32,
                (r * v.sin()) as f32,
            ]);
        }
    }
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let a = (i * m + j) as u32;
            let b = (((i + 1) % n) * m + j) as u32;
            let c = (((i + 1) % n) * m + (j + 1) % m) as u32;
            let d = (i * m + (j + 1) % m) as u32;
            // Diagonals flipped in an irregular pattern: a regular torus has every vertex alike,
            // and the structural partition then has only the vertex order to go by, which
            // welding takes from the positions (and so from the mark).
            if (i * 31 + j * 17 + i * j) % 7 == 0 {
                t.extend_from_slice(&[a, b, d, b, c, d]);
            } else {
                t.extend_from_slice(&[a, b, c, a, c, d]);
            }
        }
    }
    (p, t)
}

fn f32_bytes(p: &[[f32; 3]]) -> Vec<u8> {
    p.iter().flatten().flat_map(|c| c.to_le_bytes()).collect()
}

fn bounds(p: &[[f32; 3]]) -> (Vec<f64>, Vec<f64>) {
    let lo = (0..3).map(|c| p.iter().map(|v| v[c] as f64).fold(f64::INFINITY, f64::min)).collect();
    let hi = (0..3).map(|c| p.iter().map(|v| v[c] as f64).fold(f64::NEG_INFINITY, f64::max)).collect();
    (lo, hi)
}

/// A one-mesh glTF: POSITION (accessor 0, float) in view 0, u32 indices (accessor 1) in view 1,
/// one buffer of `bin`; extra fields exercise "untouched".
fn basic(p: &[[f32; 3]], t: &[u32]) -> (Value, Vec<u8>) {
    let mut bin = f32_bytes(p);
    let pos_len = bin.len();
    bin.extend(t.iter().flat_map(|i| i.to_le_bytes()));
    let (lo, hi) = bounds(p);
    let json = json!({
        "asset": {"version": "2.0", "generator": "meshmark tests", "extras": {"note": "kept"}},
        "extensionsUsed": ["EXT_unknown_thing"],
        "scene": 0,
        "scenes": [{"nodes": [0], "name": "scene"}],
        "nodes": [{"mesh": 0, "name": "torus node"}],
        "meshes": [{"name": "torus", "primitives": [{"attributes": {"POSITION": 0}, "indices": 1, "mode": 4,
            "extensions": {"EXT_unknown_thing": {"x": 1}}}]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": p.len(), "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 1, "componentType": 5125, "count": t.len(), "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": pos_len, "target": 34962},
            {"buffer": 0, "byteOffset": pos_len, "byteLength": t.len() * 4, "target": 34963}
        ],
        "buffers": [{"byteLength": bin.len()}]
    });
    (json, bin)
}

fn to_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut b = bin.to_vec();
    b.resize(bin.len().div_ceil(4) * 4, 0);
    container::write_glb(serde_json::to_string(json).unwrap().as_bytes(), None, &[(0x004E_4942, &b)])
}

fn with_uri(json: &Value, buffer: usize, uri: &str) -> Vec<u8> {
    let mut j = json.clone();
    j["buffers"][buffer]["uri"] = Value::String(uri.into());
    serde_json::to_string_pretty(&j).unwrap().into_bytes()
}

fn data_uri(bin: &[u8]) -> String {
    format!("data:application/octet-stream;base64,{}", String::from_utf8(container::base64_encode(bin, true)).unwrap())
}

fn sib(name: &str, b: &[u8]) -> Vec<(String, Vec<u8>)> {
    vec![(name.to_string(), b.to_vec())]
}

/// Text outside number tokens (and outside `skip`, e.g. a uri that must change) is identical.
fn same_text_but_numbers(a: &[u8], b: &[u8], skip: &[&str]) {
    let norm = |t: &[u8]| -> String {
        let mut s = String::from_utf8(t.to_vec()).unwrap();
        for k in skip {
            s = s.replace(k, "");
        }
        s.chars().filter(|c| !matches!(c, '0'..='9' | '.' | '-' | 'e' | 'E' | '+')).collect()
    };
    assert_eq!(norm(a), norm(b));
}

fn read_back(name: &str, files: &[io::OutputFile], extra: &[(String, Vec<u8>)]) -> pipeline::ExtractReport {
    let mut s: Vec<(String, Vec<u8>)> = files[1..].iter().map(|f| (f.name.clone(), f.bytes.clone())).collect();
    s.extend(extra.iter().cloned());
    let _ = name;
    pipeline::extract_files(&files[0].name, &files[0].bytes, &s, &[], &xopts("synth", None)).unwrap()
}

#[test]
fn external_buffer_is_rewritten_beside_the_output() {
    let (p, t) = torus(48, 32);
    let (json, bin) = basic(&p, &t);
    let gltf = with_uri(&json, 0, "torus mesh.bin");
    let e = io::read("t.gltf", &gltf).unwrap_err();
    assert_eq!(e, MeshmarkError::MissingFile { name: "torus mesh.bin".into() });
    assert!(e.to_string().contains("'torus mesh.bin'"), "{e}");
    let siblings = sib("torus mesh.bin", &bin);
    let same = io::read_set("t.gltf", &gltf, &siblings).unwrap();
    assert_eq!(same.write_files(&same.mesh().positions, "out.gltf").unwrap().len(), 1, "nothing moved: one file");
    let (files, report) = pipeline::embed_files("t.gltf", &gltf, &siblings, "out file.gltf", &opts("synth")).unwrap();
    assert_eq!(report.format, "glTF");
    assert_eq!(files.iter().map(|f| f.name.as_str()).collect::<Vec<_>>(), ["out file.gltf", "out file.bin"]);
    let text = String::from_utf8(files[0].bytes.clone()).unwrap();
    assert!(text.contains("\"uri\": \"out%20file.bin\""), "{text}");
    same_text_but_numbers(&gltf, &files[0].bytes, &["torus mesh.bin", "out%20file.bin"]);
    assert_eq!(files[1].bytes.len(), bin.len());
    assert_eq!(files[1].bytes[p.len() * 12..], bin[p.len() * 12..], "index bytes untouched");
    let found = read_back("out file.gltf", &files, &[]);
    assert_eq!(found.bit_errors, Some(0));
    // An output named so that its buffer would replace an input is refused.
    let e = pipeline::embed_files("t.gltf", &gltf, &siblings, "torus mesh.gltf", &opts("synth")).unwrap_err();
    assert!(e.to_string().contains("a file this glTF reads"), "{e}");
}

#[test]
fn untouched_external_buffers_keep_their_uri() {
    let (p, t) = torus(48, 32);
    let (mut json, bin) = basic(&p, &t);
    let pos_len = p.len() * 12;
    json["bufferViews"][1] = json!({"buffer": 1, "byteOffset": 0, "byteLength": t.len() * 4});
    json["buffers"] = json!([{"byteLength": pos_len, "uri": "pos.bin"}, {"byteLength": t.len() * 4, "uri": "idx.bin"}]);
    let gltf = serde_json::to_vec(&json).unwrap();
    let siblings =
        vec![("pos.bin".to_string(), bin[..pos_len].to_vec()), ("idx.bin".to_string(), bin[pos_len..].to_vec())];
    let (files, _) = pipeline::embed_files("t.gltf", &gltf, &siblings, "m.gltf", &opts("synth")).unwrap();
    assert_eq!(files.len(), 2);
    let out: Value = serde_json::from_slice(&files[0].bytes).unwrap();
    assert_eq!(out["buffers"][0]["uri"], "m.bin");
    assert_eq!(out["buffers"][1]["uri"], "idx.bin");
    assert_eq!(read_back("m.gltf", &files, &siblings[1..]).bit_errors, Some(0));
}

#[test]
fn data_uri_buffers_are_re_encoded_in_place() {
    let (p, t) = torus(48, 32);
    let (json, bin) = basic(&p, &t);
    let uri = data_uri(&bin);
    let gltf = with_uri(&json, 0, &uri);
    let doc = io::read("t.gltf", &gltf).unwrap();
    assert_eq!(io::detect("", &gltf).unwrap(), FormatKind::Gltf);
    assert_eq!(doc.write(&doc.mesh().positions).unwrap(), gltf);
    let (out, _) = pipeline::embed_file("t.gltf", &gltf, &opts("synth")).unwrap();
    let v: Value = serde_json::from_slice(&out).unwrap();
    let new_uri = v["buffers"][0]["uri"].as_str().unwrap().to_string();
    assert_eq!(new_uri.len(), uri.len(), "base64 of as many bytes is as long");
    same_text_but_numbers(&gltf, &out, &[&uri, &new_uri]);
    let new_bin =
        container::base64_decode(v["buffers"][0]["uri"].as_str().unwrap().split(',').nth(1).unwrap().as_bytes())
            .unwrap();
    assert_eq!(new_bin[p.len() * 12..], bin[p.len() * 12..]);
    let found = pipeline::extract_file("t.gltf", &out, &xopts("synth", None)).unwrap();
    assert_eq!(found.bit_errors, Some(0));
    // Bad base64 names the buffer.
    let bad = with_uri(&json, 0, &uri.replacen('A', "*", 1));
    let e = io::read("t.gltf", &bad).unwrap_err().to_string();
    assert!(e.contains("buffer 0: bad base64"), "{e}");
}

#[test]
fn interleaved_attributes_keep_their_other_bytes() {
    let (p, t) = torus(48, 32);
    let n = p.len();
    // POSITION and a fake NORMAL interleaved, stride 24.
    let mut bin = Vec::with_capacity(n * 24 + t.len() * 2);
    for (i, v) in p.iter().enumerate() {
        bin.extend(v.iter().flat_map(|c| c.to_le_bytes()));
        bin.extend([i as f32, -(i as f32), 0.5].iter().flat_map(|c| c.to_le_bytes()));
    }
    bin.extend(t.iter().flat_map(|&i| (i as u16).to_le_bytes()));
    let (lo, hi) = bounds(&p);
    let json = json!({
        "asset": {"version": "2.0"},
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
        "accessors": [
            {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5123, "count": t.len(), "type": "SCALAR"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": n * 24, "byteStride": 24},
            {"buffer": 0, "byteOffset": n * 24, "byteLength": t.len() * 2}
        ],
        "buffers": [{"byteLength": bin.len()}]
    });
    let glb = to_glb(&json, &bin);
    let (out, _) = pipeline::embed_file("t.glb", &glb, &opts("synth")).unwrap();
    only_positions_changed(&glb, &out);
    let (_, new_bin) = split_glb(&out);
    for i in 0..n {
        assert_eq!(new_bin[i * 24 + 12..i * 24 + 24], bin[i * 24 + 12..i * 24 + 24]);
    }
    assert_eq!(pipeline::extract_file("t.glb", &out, &xopts("synth", None)).unwrap().bit_errors, Some(0));
}

#[test]
fn sparse_positions_are_read_and_written_where_they_come_from() {
    let (p, t) = torus(48, 32);
    let n = p.len();
    let (json, bin) = basic(&p, &t);
    // The base holds junk for the first 200 vertices; the sparse part gives their values.
    let shifted: Vec<[f32; 3]> =
        p.iter().enumerate().map(|(i, v)| if i < 200 { [9.0, 9.0, 9.0] } else { *v }).collect();
    let mut b = f32_bytes(&shifted);
    b.extend_from_slice(&bin[n * 12..]);
    let sparse_at = b.len();
    let k = 200usize;
    b.extend((0..k as u32).flat_map(|i| i.to_le_bytes()));
    b.extend(f32_bytes(&p[..k]));
    let mut j = json.clone();
    let (lo, hi) = bounds(&p);
    j["accessors"][0]["min"] = json!(lo);
    j["accessors"][0]["max"] = json!(hi);
    j["accessors"][0]["sparse"] = json!({"count": k, "indices": {"bufferView": 2, "componentType": 5125},
        "values": {"bufferView": 3}});
    j["bufferViews"] = json!([
        j["bufferViews"][0], j["bufferViews"][1],
        {"buffer": 0, "byteOffset": sparse_at, "byteLength": k * 4},
        {"buffer": 0, "byteOffset": sparse_at + k * 4, "byteLength": k * 12}
    ]);
    j["buffers"][0]["byteLength"] = json!(b.len());
    let glb = to_glb(&j, &b);
    let doc = io::read("s.glb", &glb).unwrap();
    assert_eq!(doc.mesh().positions[0], p[0].map(|c| c as f64));
    assert_eq!(doc.mesh().positions[k], shifted[k].map(|c| c as f64));
    assert_eq!(doc.write(&doc.mesh().positions).unwrap(), glb);
    let mut moved = doc.mesh().positions.clone();
    moved[3][1] += 0.25; // a sparse vertex
    moved[k + 3][1] += 0.25; // a base vertex
    let out = doc.write(&moved).unwrap();
    let (_, nb) = split_glb(&out);
    assert_eq!(nb[..3 * 12], b[..3 * 12]);
    assert_eq!(nb[3 * 12..4 * 12], b[3 * 12..4 * 12], "the base slot of a sparse vertex stays");
    assert_ne!(nb[(k + 3) * 12..(k + 4) * 12], b[(k + 3) * 12..(k + 4) * 12]);
    let vals = sparse_at + k * 4;
    assert_ne!(nb[vals + 3 * 12..vals + 4 * 12], b[vals + 3 * 12..vals + 4 * 12]);
    let again = io::read("s.glb", &out).unwrap();
    assert_eq!(again.mesh().positions[3][1] as f32, moved[3][1] as f32);
    assert_eq!(again.mesh().positions[k + 3][1] as f32, moved[k + 3][1] as f32);
    let (out, report) = pipeline::embed_file("s.glb", &glb, &opts("synth")).unwrap();
    assert!(report.warnings.is_empty(), "{:?}", report.warnings);
    assert_eq!(pipeline::extract_file("s.glb", &out, &xopts("synth", None)).unwrap().bit_errors, Some(0));
    // Without base data, the vertices the sparse values leave out are implicit zeros: fixed.
    let mut j2 = j.clone();
    j2["accessors"][0].as_object_mut().unwrap().remove("bufferView");
    let doc = io::read("s.glb", &to_glb(&j2, &b)).unwrap();
    assert_eq!(doc.gltf().unwrap().fixed_vertices(), n - k);
}

/// The torus quantized to `comp` (5120/5122 signed, 5121/5123 unsigned), normalized, with a
/// node transform undoing the quantization scale.
fn quantized(comp: u32) -> Vec<u8> {
    let (p, t) = torus(48, 32);
    let (json, bin) = basic(&p, &t);
    let (size, max): (usize, f64) = match comp {
        5120 => (1, 127.0),
        5121 => (1, 255.0),
        5122 => (2, 32767.0),
        _ => (2, 65535.0),
    };
    let signed = matches!(comp, 5120 | 5122);
    // Unit cube mapping: local in [-1, 1] (signed) or [0, 1]; world = local * 1.5 (+ offset).
    let q: Vec<[f64; 3]> = p
        .iter()
        .map(|v| {
            v.map(|c| if signed { (c as f64 / 1.5 * max).round() } else { ((c as f64 + 1.5) / 3.0 * max).round() })
        })
        .collect();
    let stride = (3 * size).div_ceil(4) * 4;
    let mut b = vec![0u8; p.len() * stride];
    for (i, v) in q.iter().enumerate() {
        for c in 0..3 {
            let at = i * stride + c * size;
            match comp {
                5120 => b[at] = v[c] as i8 as u8,
                5121 => b[at] = v[c] as u8,
                5122 => b[at..at + 2].copy_from_slice(&(v[c] as i16).to_le_bytes()),
                _ => b[at..at + 2].copy_from_slice(&(v[c] as u16).to_le_bytes()),
            }
        }
    }
    let pos_len = b.len();
    b.extend_from_slice(&bin[p.len() * 12..]);
    let lo: Vec<f64> = (0..3).map(|c| q.iter().map(|v| v[c]).fold(f64::INFINITY, f64::min)).collect();
    let hi: Vec<f64> = (0..3).map(|c| q.iter().map(|v| v[c]).fold(f64::NEG_INFINITY, f64::max)).collect();
    let mut j = json;
    j["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
    j["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    j["accessors"][0] = json!({"bufferView": 0, "componentType": comp, "normalized": true, "count": p.len(),
        "type": "VEC3", "min": lo, "max": hi});
    j["bufferViews"][0] = json!({"buffer": 0, "byteOffset": 0, "byteLength": pos_len, "byteStride": stride});
    j["bufferViews"][1]["byteOffset"] = json!(pos_len);
    j["buffers"][0]["byteLength"] = json!(b.len());
    j["nodes"][0] = if signed {
        json!({"mesh": 0, "scale": [1.5, 1.5, 1.5]})
    } else {
        json!({"mesh": 0, "scale": [3.0, 3.0, 3.0], "translation": [-1.5, -1.5, -1.5]})
    };
    to_glb(&j, &b)
}

#[test]
fn quantized_positions_are_written_back_quantized_and_the_mark_is_measured() {
    for (comp, bits) in [(5123, 16), (5122, 16), (5121, 8), (5120, 8)] {
        let glb = quantized(comp);
        let doc = io::read("q.glb", &glb).unwrap();
        assert_eq!(doc.gltf().unwrap().quantized_bits(), Some(bits));
        assert_eq!(doc.write(&doc.mesh().positions).unwrap(), glb);
        let (out, report) = pipeline::embed_file("q.glb", &glb, &opts("synth")).unwrap();
        let q = report.quantization.clone().expect("a quantized file is checked");
        eprintln!(
            "quantized componentType {comp} ({bits}-bit): blind {} / informed {} bit errors, detected {}; warnings {:?}",
            q.blind_bit_errors, q.informed_bit_errors, q.informed_detected, report.warnings
        );
        assert_eq!(q.bits, bits);
        let (j0, _) = split_glb(&glb);
        let (j1, _) = split_glb(&out);
        assert_eq!(j0["accessors"][0]["componentType"], j1["accessors"][0]["componentType"]);
        for k in 0..3 {
            let v = j1["accessors"][0]["min"][k].as_f64().unwrap();
            assert_eq!(v, v.round(), "integer bounds for an integer accessor");
        }
        let xr = pipeline::extract_file("q.glb", &out, &xopts("synth", None)).unwrap();
        assert_eq!(xr.bit_errors, Some(q.blind_bit_errors));
        if bits == 16 {
            assert_eq!((q.blind_bit_errors, q.informed_bit_errors), (0, 0), "16-bit keeps the mark");
            assert!(report.warnings.is_empty());
        } else {
            // One step of 8 bits is ~0.4 % of the box, fifty times the mark's RMS: rounding erases it.
            assert!(q.blind_bit_errors > 0 && !report.warnings.is_empty(), "{q:?}");
            assert!(report.warnings[0].contains("8-bit"), "{:?}", report.warnings);
        }
    }
}

#[test]
fn instanced_mesh_in_a_hierarchy_is_read_once_in_world_space() {
    let (p, t) = torus(48, 32);
    let (mut json, bin) = basic(&p, &t);
    // A rotated, scaled parent with two children showing the same mesh.
    json["scenes"] = json!([{"nodes": [0]}]);
    json["nodes"] = json!([
        {"children": [1, 2], "rotation": [0.0, 0.0, 0.3826834323650898, 0.9238795325112867], "scale": [2.0, 2.0, 0.5]},
        {"mesh": 0, "translation": [5.0, 0.0, 0.0]},
        {"mesh": 0, "matrix": [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -5, 0, 0, 1]}
    ]);
    let glb = to_glb(&json, &bin);
    let doc = io::read("i.glb", &glb).unwrap();
    assert_eq!(doc.mesh().positions.len(), p.len(), "the accessor is read once");
    assert_eq!(doc.mesh().triangles.len(), t.len() / 3);
    let world = doc.gltf().unwrap().placements()[0];
    let w0 = scene::apply(&world, p[0].map(|c| c as f64));
    assert!((0..3).all(|k| (doc.mesh().positions[0][k] - w0[k]).abs() < 1e-12));
    // First instance: parent ∘ translate(5, 0, 0): the mesh centre lands at R·S·(5, 0, 0).
    let centre: f64 = doc.mesh().positions.iter().map(|q| q[0]).sum::<f64>() / p.len() as f64;
    assert!((centre - 10.0 * (std::f64::consts::PI / 4.0).cos()).abs() < 0.05, "{centre}");
    // World displacements go back through the first instance's linear part.
    let mut moved = doc.mesh().positions.clone();
    moved[7][2] += 0.01;
    moved[9][0] -= 0.02;
    let again = io::read("i.glb", &doc.write(&moved).unwrap()).unwrap();
    for v in [7, 9] {
        for k in 0..3 {
            assert!((again.mesh().positions[v][k] - moved[v][k]).abs() < 1e-6, "vertex {v}");
        }
    }
    let (out, _) = pipeline::embed_file("i.glb", &glb, &opts("synth")).unwrap();
    only_positions_changed(&glb, &out);
    assert_eq!(pipeline::extract_file("i.glb", &out, &xopts("synth", None)).unwrap().bit_errors, Some(0));
}

#[test]
fn a_mesh_shown_twice_is_read_blind_where_a_reordered_file_puts_its_first_instance() {
    // The truck's wheels are one mesh shown by two nodes, read once where the first puts them.
    // Blender's export lists the nodes in another order, so its first instance is the other
    // axle's: read as the file lists it, the blind read meets wheels the mark was not made on.
    let glb = fixture("CesiumMilkTruck.glb");
    let doc = io::read("t.glb", &glb).unwrap();
    let others = doc.other_placements();
    assert_eq!(others.len(), 1, "one mesh shown twice: one other placement");
    assert_eq!(others[0].0, "Wheels at instance 2");
    assert_eq!(others[0].1.triangles, doc.mesh().triangles);
    let moved =
        (0..doc.mesh().positions.len()).filter(|&v| others[0].1.positions[v] != doc.mesh().positions[v]).count();
    assert!(moved > 0 && moved < doc.mesh().positions.len(), "only the wheels move: {moved}");
    let (marked, _) = pipeline::embed_file("t.glb", &glb, &opts("wheels01")).unwrap();
    let (mut json, bin) = split_glb(&marked);
    for node in json["nodes"].as_array_mut().unwrap() {
        if let Some(children) = node.get_mut("children").and_then(Value::as_array_mut) {
            children.reverse();
        }
    }
    let reordered = to_glb(&json, &bin);
    let report = pipeline::extract_file("t.glb", &reordered, &xopts("wheels01", None)).unwrap();
    assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
    assert_eq!(report.part.as_deref(), Some("Wheels at instance 2"));
    // As marked, the file is read whole; another key finds nothing in either placement.
    let report = pipeline::extract_file("t.glb", &marked, &xopts("wheels01", None)).unwrap();
    assert_eq!((report.bit_errors, report.part.as_deref()), (Some(0), None), "{report:?}");
    let other_key = ExtractOptions { key: "not the key".into(), ..xopts("wheels01", None) };
    assert!(!pipeline::extract_file("t.glb", &reordered, &other_key).unwrap().detected);
    // A file without instancing has no other placement.
    assert!(io::read("d.glb", &fixture("Duck.glb")).unwrap().other_placements().is_empty());
}

#[test]
fn strips_fans_points_non_indexed_and_small_indices() {
    let p: Vec<[f32; 3]> = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.], [2., 0., 0.]];
    let mut bin = f32_bytes(&p);
    bin.extend_from_slice(&[0u8, 1, 2, 3, 4, 0, 0, 0]);
    let json = json!({
        "asset": {"version": "2.0"},
        "meshes": [{"primitives": [
            {"attributes": {"POSITION": 0}, "indices": 1, "mode": 5},
            {"attributes": {"POSITION": 0}, "indices": 1, "mode": 6},
            {"attributes": {"POSITION": 0}, "mode": 0},
            {"attributes": {"POSITION": 0}, "mode": 1},
            {"attributes": {"POSITION": 0}}
        ]}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3", "min": [0, 0, 0], "max": [2, 1, 0]},
            {"bufferView": 1, "componentType": 5121, "count": 5, "type": "SCALAR"}
        ],
        "bufferViews": [{"buffer": 0, "byteLength": 60}, {"buffer": 0, "byteOffset": 60, "byteLength": 5}],
        "buffers": [{"byteLength": 68, "uri": data_uri(&bin)}]
    });
    let doc = io::read("s.gltf", &serde_json::to_vec(&json).unwrap()).unwrap();
    assert_eq!(doc.mesh().positions.len(), 5, "one accessor shared by every primitive is read once");
    assert_eq!(
        doc.mesh().triangles,
        vec![[0, 1, 2], [2, 1, 3], [2, 3, 4], [0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 1, 2]],
        "strip (alternating winding), fan, then the non-indexed triangle list; points and lines ignored"
    );
}

fn expect(name: &str, bytes: &[u8], code: &str, text: &str) {
    let t = std::time::Instant::now();
    let Err(e) = io::read(name, bytes) else { panic!("{text}: read without an error") };
    assert!(t.elapsed().as_secs_f64() < 1.0, "{text}: slow");
    assert_eq!(e.code(), code, "{e}");
    assert!(e.to_string().contains(text), "expected '{text}' in: {e}");
}

#[test]
fn hostile_input_gives_clear_errors() {
    let (p, t) = torus(8, 6);
    let (json, bin) = basic(&p, &t);
    let glb = to_glb(&json, &bin);
    let gltf = |j: &Value| serde_json::to_vec(j).unwrap();
    let with = |f: &dyn Fn(&mut Value)| {
        let mut j = json.clone();
        f(&mut j);
        to_glb(&j, &bin)
    };
    expect("t.glb", &glb[..glb.len() - 7], "PARSE", "truncated");
    expect("t.glb", &glb[..10], "PARSE", "truncated");
    let mut m = glb.clone();
    m[0] = b'x';
    expect("t.glb", &m, "PARSE", "wrong magic");
    let mut m = glb.clone();
    let at = 12 + 8 + u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    m[at..at + 4].copy_from_slice(&0x7fff_0000u32.to_le_bytes());
    expect("t.glb", &m, "PARSE", "runs past the end of the file");
    expect("t.glb", &with(&|j| j["accessors"][0]["count"] = json!(1u64 << 31)), "COUNT_TOO_LARGE", "2147483648");
    expect("t.glb", &with(&|j| j["accessors"][0]["count"] = json!(1u64 << 40)), "COUNT_TOO_LARGE", "accessor elements");
    expect("t.glb", &with(&|j| j["accessors"][0]["byteOffset"] = json!(4)), "COUNT_TOO_LARGE", "at most");
    expect(
        "t.glb",
        &with(&|j| j["bufferViews"][0]["byteLength"] = json!(1u64 << 33)),
        "PARSE",
        "runs past the end of buffer 0",
    );
    expect("t.glb", &with(&|j| j["bufferViews"][0]["byteStride"] = json!(4)), "PARSE", "byteStride 4");
    expect("t.glb", &with(&|j| j["buffers"][0]["byteLength"] = json!(1u64 << 20)), "PARSE", "holds only");
    expect("t.glb", &with(&|j| j["accessors"][0]["componentType"] = json!(5130)), "PARSE", "unknown componentType");
    expect("t.glb", &with(&|j| j["accessors"][0]["type"] = json!("VEC2")), "PARSE", "VEC3 is required");
    expect(
        "t.glb",
        &with(&|j| j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(9)),
        "PARSE",
        "accessor 9",
    );
    expect("t.glb", &with(&|j| j["nodes"][0]["children"] = json!([0])), "PARSE", "reached twice");
    expect("t.glb", &with(&|j| j["nodes"][0]["matrix"] = json!([1, 2])), "PARSE", "16 numbers");
    expect("t.glb", &with(&|j| j["scene"] = json!(3)), "PARSE", "scene 3");
    expect(
        "t.glb",
        &with(&|j| j["extensionsUsed"] = json!(["KHR_draco_mesh_compression"])),
        "COMPRESSED",
        "KHR_draco_mesh_compression",
    );
    expect(
        "t.glb",
        &with(&|j| j["extensionsRequired"] = json!(["EXT_meshopt_compression"])),
        "COMPRESSED",
        "EXT_meshopt_compression",
    );
    expect(
        "t.glb",
        &with(
            &|j| j["accessors"][0]["sparse"] = json!({"count": 1u64 << 31, "indices": {"bufferView": 1, "componentType": 5125}, "values": {"bufferView": 0}}),
        ),
        "PARSE",
        "sparse count",
    );
    expect(
        "t.glb",
        &with(&|j| {
            j["accessors"][0]["sparse"] =
                json!({"count": 2, "indices": {"bufferView": 0, "componentType": 5125}, "values": {"bufferView": 0}})
        }),
        "PARSE",
        "sparse index",
    );
    expect("t.glb", &with(&|j| j["accessors"][1]["componentType"] = json!(5126)), "PARSE", "unsigned integers");
    expect("t.gltf", b"[1, 2]", "PARSE", "not an object");
    expect("t.gltf", b"   ", "PARSE", "empty");
    expect("t.gltf", b"{\"asset\": {\"version\": \"2.0\"}, \"accessors\": {}}", "PARSE", "JSON: invalid type");
    expect("t.gltf", &gltf(&json), "PARSE", "buffer 0 has no uri");
    let mut j = json.clone();
    j["buffers"][0]["uri"] = json!("https://example.com/x.bin");
    expect("t.gltf", &gltf(&j), "PARSE", "not a relative file");
    j["buffers"][0]["uri"] = json!("abcd\u{e9}.bin"); // a character across byte 5 ("data:" is 5)
    expect("t.gltf", &gltf(&j), "MISSING_FILE", "'abcd\u{e9}.bin'");
    j["buffers"][0]["uri"] = json!("missing.bin");
    expect("t.gltf", &gltf(&j), "MISSING_FILE", "'missing.bin'");
    // An index past the vertices, and a NaN coordinate.
    let mut b = bin.clone();
    let idx_at = p.len() * 12;
    b[idx_at..idx_at + 4].copy_from_slice(&9999u32.to_le_bytes());
    expect("t.glb", &to_glb(&json, &b), "INDEX_OUT_OF_RANGE", "9999");
    let mut b = bin.clone();
    b[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
    expect("t.glb", &to_glb(&json, &b), "NON_FINITE", "vertex 1");
    // Accessors aliasing one view cannot multiply the mesh beyond the bytes present.
    let mut j = json.clone();
    let many: Vec<Value> = (0..4000).map(|_| json!({"attributes": {"POSITION": 0}, "indices": 1})).collect();
    let accs: Vec<Value> = (0..4000).map(|_| j["accessors"][0].clone()).collect();
    j["accessors"] = Value::Array([accs, vec![j["accessors"][1].clone()]].concat());
    j["meshes"][0]["primitives"] = Value::Array(
        many.iter()
            .enumerate()
            .map(|(k, m)| {
                let mut m = m.clone();
                m["attributes"]["POSITION"] = json!(k);
                m["indices"] = json!(4000);
                m
            })
            .collect(),
    );
    let aliased = to_glb(&j, &bin);
    match io::read("t.glb", &aliased) {
        Ok(d) => assert!(d.mesh().positions.len() <= aliased.len(), "more vertices than bytes"),
        Err(e) => assert!(e.to_string().contains("shares bytes"), "{e}"),
    }
    let pos_len = p.len() * 12;
    expect(
        "t.glb",
        &with(&|j| j["bufferViews"][0]["byteOffset"] = json!(pos_len)),
        "PARSE",
        "index accessor 1 shares bytes",
    );
}

#[test]
fn new_files_from_a_mesh_read_back() {
    let (p, t) = torus(12, 8);
    let mesh = crate::mesh::RawMesh {
        positions: p.iter().map(|v| v.map(|c| c as f64 + 0.1)).collect(),
        triangles: t.chunks(3).map(|c| [c[0], c[1], c[2]]).collect(),
    };
    for (name, bytes) in [("n.glb", new_glb(&mesh)), ("n.gltf", new_gltf(&mesh))] {
        let doc = io::read(name, &bytes).unwrap();
        assert_eq!(doc.mesh().triangles, mesh.triangles, "{name}");
        let want: Vec<[f64; 3]> = mesh.positions.iter().map(|v| v.map(|c| c as f32 as f64)).collect();
        assert_eq!(doc.mesh().positions, want, "{name}");
        assert_eq!(doc.write(&doc.mesh().positions).unwrap(), bytes, "{name}");
    }
}

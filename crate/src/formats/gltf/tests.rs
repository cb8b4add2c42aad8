//! glTF tests: the GLB fixtures in tests/fixtures/meshes (identity writes, marked writes that
//! change only POSITION bytes and min/max, marks read back), and small files built here for
//! external buffers, data URIs, interleaving, sparse and quantized accessors, instancing,
//! strips and fans, and hostile input.

use super::*;
use crate::formats::{self, FormatKind};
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
        let doc = formats::read(&name, &bytes).unwrap();
        assert_eq!(doc.kind(), FormatKind::Glb);
        assert_eq!(formats::detect("", &bytes).unwrap(), FormatKind::Glb);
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
        let doc = formats::read(&name, &bytes).unwrap();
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
    assert!(text.contains("too small to carry a 64-bit mark") && text.contains("carriers"), "{text}");
}


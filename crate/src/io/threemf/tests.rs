//! Tests of the 3MF reader and writer over the real packages in tests/fixtures/formats-ext (lib3mf
//! and trimesh output) and its hostile files: meshes as read, writes that change only the model
//! part's coordinates, every other ZIP entry byte-identical, clean and quick refusals.

use super::*;
use std::path::PathBuf;
use std::time::Instant;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/formats-ext")
}

fn load(name: &str) -> Vec<u8> {
    std::fs::read(dir().join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

const PACKAGES: [&str; 6] = [
    "duck.lib3mf.3mf",
    "duck.marked.lib3mf.3mf",
    "duck.marked.trimesh.3mf",
    "truck.marked.lib3mf.3mf",
    "spot.lib3mf-from-stl.3mf",
    "spot.marked.lib3mf-from-stl.3mf",
];

/// The raw bytes of entry `i`'s local record (header and data) and of its central record less
/// the local-offset field, which a splice moves.
fn records(b: &[u8], a: &zip::Archive, i: usize) -> (Vec<u8>, Vec<u8>) {
    let e = &a.entries[i];
    let local = b[e.local_range()].to_vec();
    let mut central = b[e.central_range(b)].to_vec();
    central[e.offset_field()].fill(0);
    (local, central)
}

#[test]
fn reads_real_packages() {
    for name in PACKAGES {
        let bytes = load(name);
        assert!(sniff(&bytes), "{name}: not sniffed as 3MF");
        let (mesh, doc) = read(&bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        mesh.validate().unwrap();
        assert!(mesh.triangles.len() > 1000, "{name}: {} triangles", mesh.triangles.len());
        assert_eq!(doc.unit(), "millimeter");
        assert_eq!(doc.model_part(), "3D/3dmodel.model");
    }
}

#[test]
fn build_and_component_transforms_are_applied() {
    // trimesh writes the duck's node scale (0.01) on the build item, lib3mf bakes it in: the two
    // files give the same world-space duck to the precision of their numbers.
    let (a, _) = read(&load("duck.marked.trimesh.3mf")).unwrap();
    let (b, _) = read(&load("duck.marked.lib3mf.3mf")).unwrap();
    assert_eq!(a.positions.len(), b.positions.len());
    let size = |m: &RawMesh| {
        let (mut lo, mut hi) = ([f64::MAX; 3], [f64::MIN; 3]);
        for p in &m.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        (0..3).map(|k| hi[k] - lo[k]).collect::<Vec<_>>()
    };
    let (sa, sb) = (size(&a), size(&b));
    for k in 0..3 {
        assert!((sa[k] - sb[k]).abs() < 1e-3 * sb[k], "extent {k}: {} vs {}", sa[k], sb[k]);
    }
}

#[test]
fn unchanged_positions_give_the_input_back() {
    for name in PACKAGES {
        let bytes = load(name);
        let (mesh, doc) = read(&bytes).unwrap();
        assert_eq!(doc.write(&mesh.positions, &mesh.positions).unwrap(), bytes, "{name}");
    }
}

#[test]
fn a_write_changes_only_the_model_coordinates() {
    for name in ["duck.marked.trimesh.3mf", "truck.marked.lib3mf.3mf", "spot.lib3mf-from-stl.3mf"] {
        let bytes = load(name);
        let (mesh, doc) = read(&bytes).unwrap();
        let scale = mesh.positions.iter().flatten().fold(0.0f64, |a, c| a.max(c.abs()));
        let moved: Vec<[f64; 3]> = mesh
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let d = 1e-4 * scale * (((i * 7919) % 13) as f64 - 6.0) / 6.0;
                [p[0] + d, p[1] - d, p[2] + 0.5 * d]
            })
            .collect();
        let out = doc.write(&mesh.positions, &moved).unwrap();
        let before = zip::Archive::read(&bytes).unwrap();
        let after = zip::Archive::read(&out).unwrap();
        assert_eq!(before.entries.len(), after.entries.len());
        for i in 0..before.entries.len() {
            assert_eq!(before.entries[i].name, after.entries[i].name);
            if i == doc.model_entry {
                continue;
            }
            assert_eq!(
                records(&bytes, &before, i),
                records(&out, &after, i),
                "{name}: entry {}",
                before.entries[i].name
            );
        }
        // The tail after the central directory (end record, comment) is the input's but for
        // the directory offset.
        let (mesh2, doc2) = read(&out).unwrap();
        assert_eq!(mesh2.triangles, mesh.triangles, "{name}");
        for (p, q) in mesh2.positions.iter().zip(&moved) {
            for k in 0..3 {
                assert!((p[k] - q[k]).abs() <= 1e-9 * scale, "{name}: {p:?} vs {q:?}");
            }
        }
        assert_eq!(doc2.unit(), doc.unit());
        // Outside the coordinates that changed, the model part's text is the input's.
        let old_model = before.inflate(&bytes, doc.model_entry).unwrap();
        let new_model = after.inflate(&out, doc.model_entry).unwrap();
        let strip = |m: &[u8]| -> Vec<u8> {
            let s = String::from_utf8_lossy(m);
            let mut o = String::new();
            let mut in_num = false;
            for c in s.chars() {
                let num = c.is_ascii_digit() || matches!(c, '.' | '-' | 'e' | 'E' | '+');
                if num && !in_num {
                    o.push('#');
                }
                if !num {
                    o.push(c);
                }
                in_num = num;
            }
            o.into_bytes()
        };
        assert_eq!(strip(&old_model), strip(&new_model), "{name}: text outside the numbers changed");
        // Deterministic: the same write twice gives the same bytes.
        assert_eq!(doc.write(&mesh.positions, &moved).unwrap(), out);
    }
}

#[test]
fn hostile_packages_are_refused_quickly() {
    let hostile = dir().join("hostile");
    let mut n = 0;
    for entry in std::fs::read_dir(&hostile).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "3mf") {
            continue;
        }
        let bytes = std::fs::read(&path).unwrap();
        let t = Instant::now();
        let result = read(&bytes);
        let took = t.elapsed().as_secs_f64();
        let name = path.file_name().unwrap().to_string_lossy();
        match result {
            Ok((mesh, _)) => panic!("{name}: read as {} vertices", mesh.positions.len()),
            Err(e) => assert!(!e.to_string().is_empty(), "{name}"),
        }
        assert!(took < 1.0, "{name}: {took:.2} s");
        n += 1;
    }
    assert!(n >= 15, "only {n} hostile 3MF files");
}

#[test]
fn truncations_and_byte_flips_never_panic() {
    let bytes = load("duck.marked.trimesh.3mf");
    for cut in (0..bytes.len()).step_by(bytes.len() / 97) {
        let _ = read(&bytes[..cut]);
    }
    let mut state = 0x1234_5678_9abc_def0u64;
    for _ in 0..300 {
        let mut b = bytes.clone();
        for _ in 0..4 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let at = (state >> 33) as usize % b.len();
            b[at] ^= (state >> 13) as u8 | 1;
        }
        let _ = read(&b);
    }
}

#[test]
fn xml_refusals() {
    for (xml, want) in [
        (&b"<!DOCTYPE m [<!ENTITY a 'x'>]><model/>"[..], "DTD"),
        (b"<model><resources></model>", "closes"),
        (b"<model><resources>", "ends inside"),
        (b"<model a=1/>", "quotes"),
        (b"<mesh/>", "root element"),
    ] {
        let e = parse_model(xml, "3D/3dmodel.model").err().expect("refused").to_string();
        assert!(e.contains(want), "{e}");
    }
    let deep = format!("<model>{}", "<a>".repeat(200));
    assert!(parse_model(deep.as_bytes(), "m").err().unwrap().to_string().contains("deep"));
}

#[test]
fn crc32_matches_the_zip_checksum() {
    assert_eq!(zip::crc32(b"123456789"), 0xCBF4_3926);
    assert_eq!(zip::crc32(b""), 0);
}

#[test]
fn transforms_invert() {
    let t = parse_transform(b"0.98434 -0.176278 0 0.176278 0.98434 0 0 0 2 -1.35 0.42 3", "t").unwrap();
    let inv = t.inverse().unwrap();
    let p = [1.5, -2.25, 0.75];
    let q = inv.apply(&t.apply(&p));
    for k in 0..3 {
        assert!((p[k] - q[k]).abs() < 1e-12);
    }
    assert!(parse_transform(b"1 0 0 0 1 0 0 0 1 0 0", "t").is_err());
    assert!(parse_transform(b"1 0 0 0 1 0 0 0 1 0 0 nan", "t").is_err());
    assert!(parse_transform(b"0 0 0 0 0 0 0 0 0 0 0 0", "t").unwrap().inverse().is_none());
}

#[test]
fn a_new_package_reads_back() {
    let (mesh, _) = read(&load("spot.lib3mf-from-stl.3mf")).unwrap();
    let bytes = write_new(&mesh);
    assert_eq!(write_new(&mesh), bytes, "deterministic");
    let (back, doc) = read(&bytes).unwrap();
    assert_eq!(back.positions, mesh.positions);
    assert_eq!(back.triangles, mesh.triangles);
    assert_eq!(doc.unit(), "millimeter");
}

#[test]
fn an_object_used_twice_joins_once_and_offers_its_other_use() {
    // Object 1 (a triangle pair) is used by two components of object 2, 10 mm apart, and object 3
    // (one triangle) by the build directly: two parts, and one other placement of object 1.
    let model = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
<model unit=\"millimeter\" xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\"><resources>\
<object id=\"1\" type=\"model\"><mesh><vertices><vertex x=\"0\" y=\"0\" z=\"0\"/><vertex x=\"1\" y=\"0\" z=\"0\"/>\
<vertex x=\"0\" y=\"1\" z=\"0\"/><vertex x=\"1\" y=\"1\" z=\"0\"/></vertices><triangles><triangle v1=\"0\" v2=\"1\" v3=\"2\"/>\
<triangle v1=\"1\" v2=\"3\" v3=\"2\"/></triangles></mesh></object>\
<object id=\"3\" type=\"model\"><mesh><vertices><vertex x=\"0\" y=\"0\" z=\"5\"/><vertex x=\"1\" y=\"0\" z=\"5\"/>\
<vertex x=\"0\" y=\"1\" z=\"5\"/></vertices><triangles><triangle v1=\"0\" v2=\"1\" v3=\"2\"/></triangles></mesh></object>\
<object id=\"2\" type=\"model\"><components><component objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 10 0 0\"/>\
<component objectid=\"1\" transform=\"1 0 0 0 1 0 0 0 1 20 0 0\"/></components></object></resources>\
<build><item objectid=\"2\"/><item objectid=\"3\"/></build></model>\n";
    let (mesh, doc) = read(&package(model.as_bytes())).unwrap();
    assert_eq!((mesh.positions.len(), mesh.triangles.len()), (7, 3), "object 1 joins once");
    assert_eq!(mesh.positions[0], [10.0, 0.0, 0.0], "placed by its first use");
    let parts: Vec<&str> = doc.parts.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(parts, ["object 1", "object 3"]);
    let others = doc.other_placements(&mesh);
    assert_eq!(others.len(), 1);
    assert_eq!(others[0].0, "object 1 at use 2");
    assert_eq!(others[0].1[0], [20.0, 0.0, 0.0]);
    assert_eq!(others[0].1[3], [21.0, 1.0, 0.0]);
    assert_eq!(others[0].1[4..], mesh.positions[4..], "object 3 stays");
}

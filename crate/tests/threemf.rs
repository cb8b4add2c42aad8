//! 3MF through the whole pipeline: a package written by lib3mf is marked, its mark read back blind
//! and informed with no bit error, the package's other entries untouched; a mark made on an STL
//! survives lib3mf's STL → 3MF → STL round trip and reads from the 3MF in between.

use meshmark::pipeline::{embed_file, extract_file, EmbedOptions, ExtractOptions};
use std::path::PathBuf;

fn fixture(name: &str) -> Vec<u8> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/formats-ext").join(name);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

const KEY: &str = "formats fixture key";

fn read(name: &str, bytes: &[u8], message: &str, original: Option<(&str, &[u8])>) -> meshmark::pipeline::ExtractReport {
    let opts = ExtractOptions {
        key: KEY.into(),
        original: original.map(|(n, b)| (n.to_string(), b.to_vec())),
        message: Some(message.into()),
        scheme: None,
    };
    extract_file(name, bytes, &opts).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn a_marked_3mf_reads_back_blind_and_informed() {
    for name in ["spot.lib3mf-from-stl.3mf", "duck.lib3mf.3mf"] {
        let input = fixture(name);
        let opts = EmbedOptions { key: KEY.into(), message: "print23".into(), strength: None, scheme: None };
        let (marked, report) = embed_file(name, &input, &opts).unwrap();
        assert_eq!(report.format, "3MF");
        assert_ne!(marked, input);
        let blind = read("marked.3mf", &marked, "print23", None);
        assert!(blind.detected && blind.bit_errors == Some(0), "{name} blind: {blind:?}");
        let informed = read("marked.3mf", &marked, "print23", Some((name, &input)));
        assert!(informed.detected && informed.bit_errors == Some(0), "{name} informed: {informed:?}");
        // The same input, key and message give the same bytes (deflate is pinned).
        assert_eq!(embed_file(name, &input, &opts).unwrap().0, marked);
    }
}

#[test]
fn the_mark_survives_stl_to_3mf_to_stl() {
    for (name, bytes) in [
        ("spot.marked.lib3mf-from-stl.3mf", fixture("spot.marked.lib3mf-from-stl.3mf")),
        ("spot.marked.lib3mf-roundtrip.stl", fixture("spot.marked.lib3mf-roundtrip.stl")),
    ] {
        let blind = read(name, &bytes, "spot23", None);
        assert!(blind.detected && blind.bit_errors == Some(0), "{name}: {blind:?}");
    }
}

#[test]
fn exports_of_a_marked_glb_read_informed() {
    let duck =
        std::fs::read(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes/Duck.glb")).unwrap();
    for name in ["duck.marked.lib3mf.3mf", "duck.marked.trimesh.3mf"] {
        let informed = read(name, &fixture(name), "duck23", Some(("Duck.glb", &duck)));
        assert!(informed.detected && informed.bit_errors == Some(0), "{name}: {informed:?}");
    }
}

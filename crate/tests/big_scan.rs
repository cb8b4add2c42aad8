//! A scan over the size the robust scheme decomposes whole (the bunny subdivided to 2.3 M
//! vertices, with noise for detail) is marked through its proxy and read back against the
//! original: after the attacks that keep its vertices and after a simplification, never blind,
//! and an unmarked copy is not taken for marked.

mod common;

use meshmark::attack;
use meshmark::mesh::{RawMesh, REDUCE_ABOVE};
use meshmark::pipeline::{embed_mesh, extract_prepared, prepare_original, EmbedOptions, ExtractOptions};

fn scan() -> RawMesh {
    let mut m = common::load("stanford-bunny.obj");
    for _ in 0..3 {
        m = attack::subdivide::midpoint(&m).unwrap();
    }
    attack::noise::noise(&m, 0.02, 5).unwrap()
}

#[test]
fn a_scan_is_marked_through_its_proxy_and_read_against_its_original() {
    let raw = scan();
    assert!(raw.positions.len() > REDUCE_ABOVE, "{} vertices", raw.positions.len());
    let opts = EmbedOptions { key: "scan key".into(), message: "buyer007".into(), strength: None, scheme: None };
    let (positions, report) = embed_mesh(&raw, &opts).unwrap();
    assert!(report.welded_vertices < 600_000, "proxy of {} vertices", report.welded_vertices);
    assert!(report.mrms_percent <= 0.0086 && report.hausdorff_percent <= 0.1, "{report:?}");
    assert!(report.warnings.iter().any(|w| w.contains("proxy")), "{:?}", report.warnings);
    // Every vertex moved, continuously: no crack at the cells' faces.
    assert!(positions.iter().zip(&raw.positions).filter(|(a, b)| a == b).count() < raw.positions.len() / 100);
    let marked = RawMesh { positions, triangles: raw.triangles.clone() };

    let original = prepare_original(&raw, None).unwrap();
    assert!(original.mesh.reduction().is_some());
    let read =
        ExtractOptions { key: "scan key".into(), original: None, message: Some("buyer007".into()), scheme: None };
    let cases = [
        ("untouched", marked.clone()),
        ("noise 0.3 %", attack::noise::noise(&marked, 0.3, 9).unwrap()),
        ("quantization 9 bits", attack::quantize::quantize(&marked, 9).unwrap()),
        ("similarity", attack::similarity::similarity(&marked, 3).0),
        ("crop 50 %", attack::crop::crop(&marked, 50.0, 4).unwrap()),
        ("simplification 90 %", attack::simplify::simplify_share(&marked, 90.0).unwrap()),
    ];
    for (name, suspect) in &cases {
        let r = extract_prepared(suspect, Some(&original), &read).unwrap();
        assert_eq!(r.bit_errors, Some(0), "{name}: {r:?}");
        assert!(r.detected && r.message_found == Some(true), "{name}: {r:?}");
    }

    // The original itself, and the marked copy under another key, show nothing.
    let unmarked = extract_prepared(&raw, Some(&original), &read).unwrap();
    assert!(!unmarked.detected && unmarked.message_found != Some(true), "{unmarked:?}");
    let other = ExtractOptions { key: "another key".into(), ..read.clone() };
    let wrong = extract_prepared(&marked, Some(&original), &other).unwrap();
    assert!(!wrong.detected && wrong.message_found != Some(true), "{wrong:?}");
    // Blind, the proxy's mark is not there to read (its own proxy falls on other cells), and
    // nothing is claimed.
    let blind = extract_prepared(&marked, None, &read).unwrap();
    assert!(!blind.detected && blind.message_found != Some(true), "{blind:?}");
}

//! Verdicts on unmarked meshes and under wrong keys: never `detected`, and `pValue` no smaller
//! than the observed rate (a share t of the trials at most reaches p ≤ t). The full measurement
//! over every shared mesh is `npm run bench:false-positives`; this is its quick form for CI.

use meshmark::mesh::RawMesh;
use meshmark::pipeline::{embed_mesh, prepare_original, prepare_suspect, read_prepared, EmbedOptions, ExtractOptions};

fn fixture(name: &str) -> RawMesh {
    let path = format!("{}/../tests/fixtures/meshes/{name}", env!("CARGO_MANIFEST_DIR"));
    meshmark::io::read(name, &std::fs::read(path).unwrap()).unwrap().mesh().clone()
}

fn keys(n: usize, salt: &str) -> impl Iterator<Item = ExtractOptions> + '_ {
    (0..n).map(move |i| ExtractOptions { key: format!("{salt}-{i}"), ..Default::default() })
}

#[test]
fn unmarked_meshes_and_wrong_keys_are_not_detected_and_p_values_are_calibrated() {
    let mut p_values = Vec::new();
    for name in ["spot.obj", "cow.obj"] {
        let raw = fixture(name);
        let original = prepare_original(&raw, None).unwrap();
        let owner = EmbedOptions { key: "the owner".into(), message: "owner".into(), ..Default::default() };
        let marked = RawMesh { positions: embed_mesh(&raw, &owner).unwrap().0, triangles: raw.triangles.clone() };
        for (label, suspect) in [("unmarked", &raw), ("marked", &marked)] {
            for against in [None, Some(&original)] {
                let prepared = prepare_suspect(suspect, against, None).unwrap();
                for opts in keys(25, label) {
                    let r = read_prepared(&prepared, against, &opts).unwrap();
                    assert!(
                        !r.detected,
                        "{name} {label} {}: detected under key {} (p {})",
                        r.evidence, opts.key, r.p_value
                    );
                    p_values.push(r.p_value);
                }
            }
        }
    }
    let n = p_values.len() as f64;
    for t in [0.5, 0.2, 0.1] {
        let observed = p_values.iter().filter(|&&p| p <= t).count() as f64 / n;
        let slack = 3.0 * (t * (1.0 - t) / n).sqrt();
        assert!(observed <= t + slack, "p ≤ {t} in {observed} of {n} trials: p-values too small");
    }
}

#[test]
fn the_right_key_is_detected_from_the_same_prepared_suspect() {
    let raw = fixture("spot.obj");
    let owner = EmbedOptions { key: "the owner".into(), message: "owner".into(), ..Default::default() };
    let marked = RawMesh { positions: embed_mesh(&raw, &owner).unwrap().0, triangles: raw.triangles.clone() };
    let prepared = prepare_suspect(&marked, None, None).unwrap();
    let wrong = read_prepared(&prepared, None, &ExtractOptions { key: "not the owner".into(), ..Default::default() });
    let right = read_prepared(&prepared, None, &ExtractOptions { key: "the owner".into(), ..Default::default() });
    assert!(!wrong.unwrap().detected);
    let right = right.unwrap();
    assert!(right.detected);
    assert_eq!(right.message.as_deref(), Some("owner"));
}

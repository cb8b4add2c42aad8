//! Registration recovers a known random similarity from any pose on real meshes, also after
//! cropping, heavy simplification, noise, subdivision and renumbering; bad inputs are errors.

mod common;
use common::*;
use meshmark::attack;
use meshmark::mesh::RawMesh;
use meshmark::numeric::similarity::Similarity;
use meshmark::numeric::vec3::{norm, sub};
use meshmark::pipeline::{embed_file, extract_file, EmbedOptions, ExtractOptions};
use meshmark::verify::register::{register, Reference, RegisterOptions};
use meshmark::MeshmarkError;

/// Attacks `mesh`, renumbers it and moves it by a random similarity; registers it back and
/// checks rotation (< 0.5°), scale (< 0.5 %), the position of the original's bounding box
/// centre (< 0.5 % of the diagonal) and the residual (< `max_rms` % of the diagonal).
fn check(reference: &Reference, raw: &RawMesh, att: &str, level: f64, seed: u64, max_rms: f64) {
    let attacked = if att == "none" { raw.clone() } else { attack::apply(att, level, raw, seed).unwrap() };
    let renumbered = attack::reorder::reorder(&attacked, seed ^ 0x55);
    let (suspect, sim) = attack::similarity::similarity(&renumbered, seed.wrapping_add(1000));
    let reg = reference.register_mesh(&suspect, &RegisterOptions::default()).unwrap();
    let truth = sim.inverse();
    let diag = reference.diagonal();
    let angle = reg.transform.rotation_angle_to(&truth);
    let scale_err = (reg.transform.scale / truth.scale - 1.0).abs();
    let c = raw.positions[0];
    let moved = norm(sub(reg.transform.apply(sim.apply(c)), c)) / diag;
    let what = format!(
        "{att} {level} seed {seed}: angle {angle:.4}°, scale error {:.4} %, offset {:.4} %, rms {:.4} %, overlap {:.2}",
        scale_err * 100.0,
        moved * 100.0,
        reg.rms_percent,
        reg.overlap
    );
    assert!(angle < 0.5, "{what}");
    assert!(scale_err < 0.005, "{what}");
    assert!(moved < 0.005, "{what}");
    assert!(reg.rms_percent < max_rms, "{what}");
    assert!(reg.overlap > 0.3 && reg.overlap <= 1.0, "{what}");
}

fn suite(name: &str, seeds: &[u64]) {
    let w = welded(name);
    let raw = as_raw(&w);
    let reference = Reference::new(&w.positions, &w.triangles).unwrap();
    for &seed in seeds {
        check(&reference, &raw, "none", 0.0, seed, 1e-4);
        check(&reference, &raw, "crop", 30.0, seed, 1e-4);
        check(&reference, &raw, "crop", 50.0, seed, 1e-4);
        check(&reference, &raw, "simplify", 90.0, seed, 0.25);
        check(&reference, &raw, "noise", 0.5, seed, 0.25);
    }
}

#[test]
fn registers_the_bunny() {
    suite("stanford-bunny.obj", &[1, 2]);
}

#[test]
fn registers_spot() {
    suite("spot.obj", &[1, 2, 3, 4]);
}

#[test]
fn registers_fandisk() {
    suite("fandisk.obj", &[1, 2, 3, 4]);
}

#[test]
fn registers_subdivided_and_combined_attacks() {
    for name in ["spot.obj", "cow.obj"] {
        let w = welded(name);
        let raw = as_raw(&w);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        for seed in [5, 6] {
            check(&reference, &raw, "subdivide-loop", 0.0, seed, 0.1);
            check(&reference, &raw, "subdivide-midpoint", 0.0, seed, 1e-4);
            check(&reference, &raw, "simplify", 50.0, seed, 0.1);
        }
        // combined = simplify 50 % + crop 30 % + its own similarity; compose both transforms.
        for seed in [7, 8] {
            let inner = attack::combined(&raw, seed).unwrap();
            let (suspect, outer) = attack::similarity::similarity(&inner, seed + 1);
            let reg = reference.register_mesh(&suspect, &RegisterOptions::default()).unwrap();
            let comb = attack::similarity::random_similarity(attack::derive_seed(seed, 2), 1.0);
            let truth = outer.after(&comb).inverse();
            assert!(reg.transform.rotation_angle_to(&truth) < 0.5, "{name} {seed}");
            assert!((reg.transform.scale / truth.scale - 1.0).abs() < 0.005);
            assert!(reg.rms_percent < 0.1, "{}", reg.rms_percent);
        }
    }
}

#[test]
fn registration_is_deterministic_and_independent_of_numbering() {
    let w = welded("spot.obj");
    let raw = as_raw(&w);
    let (moved, _) = attack::similarity::similarity(&raw, 3);
    let a = register(&w.positions, &w.triangles, &moved).unwrap();
    let b = register(&w.positions, &w.triangles, &moved).unwrap();
    assert_eq!(a, b);
    let renumbered = attack::reorder::reorder(&moved, 9);
    let c = register(&w.positions, &w.triangles, &renumbered).unwrap();
    assert_eq!(a.transform, c.transform);
}

#[test]
fn registers_a_point_cloud() {
    let w = welded("fandisk.obj");
    let raw = as_raw(&w);
    let (moved, sim) = attack::similarity::similarity(&raw, 11);
    let cloud = RawMesh { positions: moved.positions, triangles: vec![] };
    let reg = register(&w.positions, &w.triangles, &cloud).unwrap();
    assert!(reg.transform.rotation_angle_to(&sim.inverse()) < 0.5);
    assert!(reg.rms_percent < 1e-3);
}

#[test]
fn rejects_unusable_inputs() {
    let w = welded("spot.obj");
    let reference = Reference::new(&w.positions, &w.triangles).unwrap();
    let opts = RegisterOptions::default();
    let one = vec![[1.0, 2.0, 3.0]; 5];
    assert!(matches!(reference.register(&one, &[], &opts), Err(MeshmarkError::Mismatch(_))));
    assert!(matches!(
        reference.register(&w.positions, &[[0, 1, 99_999]], &opts),
        Err(MeshmarkError::InvalidArgument(_))
    ));
    let mut nan = w.positions.clone();
    nan[0][1] = f64::NAN;
    assert!(reference.register(&nan, &w.triangles, &opts).is_err());
    assert!(matches!(Reference::new(&w.positions, &[]), Err(MeshmarkError::NoFaces)));
    assert!(Reference::new(&one, &[[0, 1, 2]]).is_err());
    let _ = Similarity::identity();
}

/// Cases an earlier version got wrong: a near-symmetric teapot (a surface of revolution whose
/// crop may lose the spout or handle) and a half cow whose moments match several parts.
#[test]
fn registers_hard_crops() {
    for (name, att, level, seeds) in [
        ("teapot.obj", "crop", 30.0, &[116u64, 117, 119][..]),
        ("teapot.obj", "crop", 50.0, &[101, 105][..]),
        ("teapot.obj", "combined", 0.0, &[100, 106][..]),
        ("cow.obj", "crop", 50.0, &[111][..]),
    ] {
        let w = welded(name);
        let raw = as_raw(&w);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        for &seed in seeds {
            let m = attack::apply(att, level, &raw, seed).unwrap();
            let (suspect, sim) = attack::similarity::similarity(&m, seed * 7 + 1);
            let reg = reference.register_mesh(&suspect, &RegisterOptions::default()).unwrap();
            let truth = if att == "combined" {
                let inner = attack::similarity::random_similarity(attack::derive_seed(seed, 2), 1.0);
                sim.after(&inner).inverse()
            } else {
                sim.inverse()
            };
            let angle = reg.transform.rotation_angle_to(&truth);
            assert!(angle < 0.5, "{name} {att} {level} seed {seed}: {angle}°");
            assert!((reg.transform.scale / truth.scale - 1.0).abs() < 0.005);
        }
    }
}

/// Half-mesh crops over many seeds: registration may still flip on a rare half whose moments and
/// shape both mislead (cow seed 106 in the welded order by grid cell, teapot seed 159 before
/// it: one in 60 each); more than two in 60 is a regression.
#[test]
fn half_crops_rarely_fail_to_register() {
    for name in ["cow.obj", "teapot.obj"] {
        let w = welded(name);
        let raw = as_raw(&w);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        let off: Vec<u64> = (100u64..160)
            .filter(|&seed| {
                let m = attack::apply("crop", 50.0, &raw, seed).unwrap();
                let (suspect, sim) = attack::similarity::similarity(&m, seed * 7 + 1);
                let reg = reference.register_mesh(&suspect, &RegisterOptions::default()).unwrap();
                reg.transform.rotation_angle_to(&sim.inverse()) > 0.5
            })
            .collect();
        assert!(off.len() <= 2, "{name}: {} of 60 half crops registered wrongly: seeds {off:?}", off.len());
    }
}

/// A suspect left where its file put it (attacked in place, renumbered, not moved) takes the
/// in-place path: it registers onto the identity, as the full search over starting poses
/// finds it, with the same residual.
#[test]
fn an_unmoved_suspect_registers_in_place_as_the_search_does() {
    let search_only = RegisterOptions { try_in_place: false, ..RegisterOptions::default() };
    for name in ["stanford-bunny.obj", "teapot.obj", "cow.obj"] {
        let w = welded(name);
        let raw = as_raw(&w);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        for (att, level) in [("none", 0.0), ("noise", 0.5), ("smooth", 10.0), ("simplify", 90.0), ("crop", 30.0)] {
            let attacked = if att == "none" { raw.clone() } else { attack::apply(att, level, &raw, 7).unwrap() };
            let suspect = attack::reorder::reorder(&attacked, 11);
            let fast = reference.register_mesh(&suspect, &RegisterOptions::default()).unwrap();
            let full = reference.register_mesh(&suspect, &search_only).unwrap();
            let what = format!("{name} {att} {level}: in place {fast:?}, searched {full:?}");
            let id = Similarity::identity();
            assert!(fast.transform.rotation_angle_to(&id) < 0.1, "{what}");
            // Smoothing shrinks a shape a little, and the fitted scale makes up for it.
            assert!((fast.transform.scale - 1.0).abs() < 5e-3, "{what}");
            // Both paths stop where trimmed ICP converges, which on a coarse copy (the teapot
            // simplified by 90 %) can differ by a few 1e-5 in scale at the same residual.
            assert!((fast.transform.scale / full.transform.scale - 1.0).abs() < 1e-4, "{what}");
            assert!(fast.transform.rotation_angle_to(&full.transform) < 0.05, "{what}");
            assert!(fast.rms_percent <= full.rms_percent * 1.01 + 1e-6, "{what}");
        }
    }
}

/// A moved suspect never takes the in-place path to a wrong pose (the suspect shrunk onto a
/// small part of the original fits closely too): a marked copy re-posed through its file reads
/// back against the original, and registers as the full search registers it.
#[test]
fn a_moved_suspect_registers_as_the_search_does() {
    let search_only = RegisterOptions { try_in_place: false, ..RegisterOptions::default() };
    let key = "correct horse battery staple";
    for name in ["spot.obj", "cow.obj"] {
        let w = welded(name);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        let path = format!("{}/../tests/fixtures/meshes/{name}", env!("CARGO_MANIFEST_DIR"));
        let bytes = std::fs::read(path).unwrap();
        let opts = EmbedOptions { key: key.into(), message: "buyer42".into(), strength: None, scheme: None };
        let (marked, _) = embed_file(name, &bytes, &opts).unwrap();
        for seed in 0..12u64 {
            let (posed, _) = attack::file::attack_file(name, &marked, "similarity", 0.0, seed, None).unwrap();
            let read = extract_file(
                name,
                &posed,
                &ExtractOptions {
                    key: key.into(),
                    original: Some((name.into(), bytes.clone())),
                    message: None,
                    scheme: None,
                },
            )
            .unwrap();
            assert_eq!(read.message.as_deref(), Some("buyer42"), "{name} seed {seed}: {read:?}");
            let suspect = as_raw(&welded_bytes(name, &posed));
            let fast = reference.register_mesh(&suspect, &RegisterOptions::default()).unwrap();
            let full = reference.register_mesh(&suspect, &search_only).unwrap();
            let what = format!("{name} seed {seed}: with in-place {fast:?}, searched {full:?}");
            assert!(fast.transform.rotation_angle_to(&full.transform) < 0.05, "{what}");
            assert!((fast.transform.scale / full.transform.scale - 1.0).abs() < 1e-4, "{what}");
        }
    }
}

fn welded_bytes(name: &str, bytes: &[u8]) -> meshmark::mesh::WeldedMesh {
    meshmark::mesh::WeldedMesh::weld(meshmark::io::read(name, bytes).unwrap().mesh()).unwrap()
}

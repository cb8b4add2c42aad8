//! Embed → extract over every mesh in tests/fixtures/meshes that the core reads, with random keys
//! and payloads: exact recovery blind and informed, wrong keys rejected, renumbered copies read.

use meshmark::pipeline::{embed_file, extract_file, EmbedOptions, ExtractOptions};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::path::PathBuf;

fn fixtures() -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes");
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| meshmark::io::detect(&p.file_name().unwrap().to_string_lossy(), &[]).is_ok())
        .filter(|p| !p.to_string_lossy().contains("bunny")) // the bunny has a suite of its own
        .map(|p| (p.file_name().unwrap().to_string_lossy().to_string(), std::fs::read(&p).unwrap()))
        .collect();
    out.sort();
    out
}

fn random_case(rng: &mut ChaCha20Rng) -> (String, String) {
    let key: String = (0..12).map(|_| (b'a' + (rng.next_u32() % 26) as u8) as char).collect();
    (key, format!("hex:{:016x}", rng.next_u64()))
}

#[test]
fn every_fixture_round_trips_exactly() {
    let mut rng = ChaCha20Rng::seed_from_u64(2026);
    let meshes = fixtures();
    assert!(meshes.len() >= 4, "fixtures missing");
    let mut failures = Vec::new();
    for (name, bytes) in &meshes {
        for scheme in ["robust", "classic"] {
            let (key, msg) = random_case(&mut rng);
            let scheme = Some(scheme.to_string());
            let opts =
                EmbedOptions { key: key.clone(), message: msg.clone(), scheme: scheme.clone(), ..Default::default() };
            let (marked, report) = match embed_file(name, bytes, &opts) {
                Ok(x) => x,
                // A toy asset (BoxTextured: 24 vertices) cannot carry 64 bits; saying so is right.
                Err(meshmark::error::MeshmarkError::TooSmall { vertices, .. }) if vertices < 100 => continue,
                Err(e) => panic!("{name} {scheme:?}: {e}"),
            };
            assert!(report.capacity >= 64, "{name}: capacity {}", report.capacity);
            for original in [None, Some((name.clone(), bytes.clone()))] {
                let informed = original.is_some();
                let x = extract_file(
                    name,
                    &marked,
                    &ExtractOptions { key: key.clone(), original, message: Some(msg.clone()), scheme: scheme.clone() },
                )
                .unwrap();
                // The seed's scheme is exact only where the file keeps f64 coordinates: GLB stores
                // f32, whose rounding flips a few of its fragile bits; it must still detect.
                let f32_storage = name.ends_with(".glb");
                let exact = x.bit_errors == Some(0) && format!("hex:{}", x.payload) == msg;
                if !x.detected || !(exact || scheme.as_deref() == Some("classic") && f32_storage) {
                    failures.push(format!("{name} informed={informed}: {x:?}"));
                }
            }
            let wrong = extract_file(
                name,
                &marked,
                &ExtractOptions {
                    key: format!("{key}-wrong"),
                    original: Some((name.clone(), bytes.clone())),
                    message: None,
                    scheme: scheme.clone(),
                },
            )
            .unwrap();
            if wrong.detected {
                failures.push(format!("{name}: wrong key detected: {wrong:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// An OBJ text of a raw mesh (for building renumbered copies).
fn to_obj(m: &meshmark::mesh::RawMesh) -> Vec<u8> {
    let mut s = String::new();
    for p in &m.positions {
        s.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
    }
    for t in &m.triangles {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    s.into_bytes()
}

#[test]
fn renumbered_copy_reads_back_blind_and_informed() {
    let name = "spot.obj";
    let bytes = fixtures().into_iter().find(|(n, _)| n == name).unwrap().1;
    let opts = EmbedOptions { key: "renumber".into(), message: "hex:a5a5f00d12345678".into(), ..Default::default() };
    let (marked, _) = embed_file(name, &bytes, &opts).unwrap();
    let doc = meshmark::io::read(name, &marked).unwrap();
    let m = doc.mesh();
    let mut rng = ChaCha20Rng::seed_from_u64(7);
    let n = m.positions.len();
    let mut perm: Vec<u32> = (0..n as u32).collect();
    for i in (1..n).rev() {
        perm.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let mut positions = vec![[0.0; 3]; n];
    for (old, &new) in perm.iter().enumerate() {
        positions[new as usize] = m.positions[old];
    }
    let mut triangles: Vec<[u32; 3]> = m.triangles.iter().map(|t| t.map(|i| perm[i as usize])).collect();
    for i in (1..triangles.len()).rev() {
        triangles.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let renumbered = to_obj(&meshmark::mesh::RawMesh { positions, triangles });
    for original in [None, Some((name.to_string(), bytes.clone()))] {
        let x = extract_file(
            name,
            &renumbered,
            &ExtractOptions { key: "renumber".into(), original, message: Some(opts.message.clone()), scheme: None },
        )
        .unwrap();
        assert_eq!(x.bit_errors, Some(0), "{x:?}");
        assert!(x.detected);
    }
}

#[test]
fn unmarked_meshes_are_not_detected() {
    let mut rng = ChaCha20Rng::seed_from_u64(99);
    for (name, bytes) in fixtures() {
        let (key, _) = random_case(&mut rng);
        for original in [None, Some((name.clone(), bytes.clone()))] {
            let x = extract_file(&name, &bytes, &ExtractOptions { key: key.clone(), original, ..Default::default() })
                .unwrap();
            assert!(!x.detected, "{name}: unmarked mesh detected: {x:?}");
        }
    }
}

#[test]
fn classic_reproduces_the_seed_on_the_bunny() {
    // The seed's table: strength 0.01 on the Stanford bunny gives 0 bit errors and ~420 carriers.
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes/stanford-bunny.obj");
    let bytes = std::fs::read(path).unwrap();
    let opts = EmbedOptions {
        key: "bunny".into(),
        message: "hex:0123456789abcdef".into(),
        strength: Some(0.01),
        scheme: Some("classic".into()),
    };
    let (marked, report) = embed_file("stanford-bunny.obj", &bytes, &opts).unwrap();
    assert!((300..=480).contains(&report.capacity), "capacity {}", report.capacity);
    assert_eq!(report.patches, 70);
    let x = extract_file(
        "stanford-bunny.obj",
        &marked,
        &ExtractOptions {
            key: "bunny".into(),
            message: Some(opts.message.clone()),
            scheme: Some("classic".into()),
            ..Default::default()
        },
    )
    .unwrap();
    assert_eq!(x.bit_errors, Some(0), "{x:?}");
    assert!(x.detected);
    // The 1,113 unreferenced vertices come out unchanged.
    let before = meshmark::io::read("a.obj", &bytes).unwrap();
    let after = meshmark::io::read("a.obj", &marked).unwrap();
    let welded = meshmark::mesh::WeldedMesh::weld(before.mesh()).unwrap();
    let unreferenced: Vec<usize> = (0..before.mesh().positions.len())
        .filter(|&i| welded.raw_to_welded[i] == meshmark::mesh::UNREFERENCED)
        .collect();
    assert_eq!(unreferenced.len(), 1113);
    for i in unreferenced {
        assert_eq!(before.mesh().positions[i], after.mesh().positions[i]);
    }
}

#[test]
fn embedding_a_mark_again_changes_nothing() {
    let name = "cow.obj";
    let bytes = fixtures().into_iter().find(|(n, _)| n == name).unwrap().1;
    let opts = EmbedOptions {
        key: "twice".into(),
        message: "twice".into(),
        strength: Some(0.2),
        scheme: Some("classic".into()),
    };
    let (once, _) = embed_file(name, &bytes, &opts).unwrap();
    let (twice, report) = embed_file(name, &once, &opts).unwrap();
    assert_eq!(once, twice, "re-embedding moved vertices");
    assert_eq!(report.mrms_percent, 0.0);
}

/// Assets whose patches repeat eigenvalues (Lantern's tubes, the vase, the helmet's rings): the
/// mark renumbers their welded vertices, Lanczos then picks another basis inside each repeated
/// eigenvalue, and only the eigenspace's norm is the same feature. Before the blind layer read
/// eigenspaces, Lantern's untouched blind reads failed for every key. Lantern still fails for
/// some keys (2 of 10 in a sweep): its structurally symmetric parts are partitioned by vertex
/// numbers, which the mark also changes (docs/algorithm.md, the blind layer).
#[test]
fn blind_reads_hold_where_eigenvalues_repeat() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/assets");
    let mut rng = ChaCha20Rng::seed_from_u64(21);
    let mut failures = Vec::new();
    for (name, exact_at_least) in [("Lantern.glb", 2), ("GlassVaseFlowers.glb", 3), ("DamagedHelmet.glb", 3)] {
        let bytes = std::fs::read(dir.join(name)).unwrap();
        let mut exact = 0;
        for _ in 0..3 {
            let (key, msg) = random_case(&mut rng);
            let opts = EmbedOptions { key: key.clone(), message: msg.clone(), ..Default::default() };
            let (marked, _) = embed_file(name, &bytes, &opts).unwrap();
            let x =
                extract_file(name, &marked, &ExtractOptions { key, message: Some(msg), ..Default::default() }).unwrap();
            if x.detected && x.bit_errors == Some(0) && x.evidence == "blind" {
                exact += 1;
            }
        }
        if exact < exact_at_least {
            failures.push(format!("{name}: {exact} of 3 keys read exactly blind"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn marks_made_with_the_legacy_structure_still_read() {
    // DamagedHelmet marked by a release that welded and numbered the legacy way (seam-end copies
    // kept apart, grid-cell numbering; key "old key 0", message "oldmark1"). Through the current
    // structure alone its informed read has 6 bit errors at p ≈ 1e-2; read with its own it is
    // exact, blind and against the original.
    let assets = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/assets");
    let original = std::fs::read(assets.join("DamagedHelmet.glb")).unwrap();
    let marked = std::fs::read(assets.join("legacy/DamagedHelmet.marked-legacy.glb")).unwrap();
    let opts = ExtractOptions { key: "old key 0".into(), message: Some("oldmark1".into()), ..Default::default() };
    let blind = extract_file("marked.glb", &marked, &opts).unwrap();
    assert_eq!((blind.bit_errors, blind.message_found), (Some(0), Some(true)), "{blind:?}");
    let informed = ExtractOptions { original: Some(("DamagedHelmet.glb".into(), original.clone())), ..opts.clone() };
    let report = extract_file("marked.glb", &marked, &informed).unwrap();
    assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
    assert!(report.log10_p_value < -100.0, "{report:?}");
    // The same through prepared meshes, as the wasm fronts read: the original released before
    // the suspect is read, and the suspect read blind.
    let mut prepared = meshmark::pipeline::Prepared::from_file("DamagedHelmet.glb", &original, &[], None).unwrap();
    prepared.release_file();
    let suspect = meshmark::io::read("marked.glb", &marked).unwrap();
    let report = prepared.extract_against_file(&suspect, &opts, &mut |_, _, _| {}).unwrap();
    assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
    assert!(report.log10_p_value < -100.0, "{report:?}");
    let mut prepared = meshmark::pipeline::Prepared::from_file("marked.glb", &marked, &[], None).unwrap();
    let report = prepared.extract_blind(&opts, &mut |_, _, _| {}).unwrap();
    assert_eq!((report.bit_errors, report.message_found), (Some(0), Some(true)), "{report:?}");
    // A mark made now reads with the current structure, whose reading settles it.
    let fresh = EmbedOptions { key: "new key".into(), message: "newmark1".into(), ..Default::default() };
    let (now, _) = embed_file("DamagedHelmet.glb", &original, &fresh).unwrap();
    let opts = ExtractOptions { key: "new key".into(), message: Some("newmark1".into()), ..Default::default() };
    let read = extract_file("now.glb", &now, &opts).unwrap();
    assert_eq!((read.bit_errors, read.message_found), (Some(0), Some(true)), "{read:?}");
}

#[test]
fn marking_opens_no_crack_where_a_file_splits_a_vertex() {
    // Every raw copy of one position (a UV seam, a hard edge, a seam's end) is moved alike, so
    // the marked surface stays closed where the original was. The legacy weld kept copies at a
    // seam's end apart and opened 161 hairline cracks on DamagedHelmet.
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures");
    let mut files: Vec<PathBuf> = ["assets", "meshes"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).unwrap().filter_map(|e| e.ok()).map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "glb" || e == "obj"))
        .filter(|p| !p.to_string_lossy().contains("bunny"))
        .collect();
    files.sort();
    let opts = EmbedOptions { key: "crack".into(), message: "crack001".into(), ..Default::default() };
    let mut checked = 0;
    for path in files {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let bytes = std::fs::read(&path).unwrap();
        let Ok((marked, _)) = embed_file(&name, &bytes, &opts) else { continue };
        let (before, after) = (meshmark::io::read(&name, &bytes).unwrap(), meshmark::io::read(&name, &marked).unwrap());
        let (before, after) = (before.mesh(), after.mesh());
        let mut first: std::collections::HashMap<[u64; 3], usize> = std::collections::HashMap::new();
        for t in &before.triangles {
            for &i in t {
                let i = i as usize;
                let at = *first.entry(before.positions[i].map(|x| (x + 0.0).to_bits())).or_insert(i);
                assert_eq!(after.positions[i], after.positions[at], "{name}: copies of vertex {at} moved apart");
            }
        }
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} fixtures marked");
}

/// A fixture marked under key "k1" with a fixed message, and the message.
fn marked_fixture(path: &str) -> (meshmark::mesh::RawMesh, String) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures");
    let name = path.rsplit('/').next().unwrap();
    let raw = meshmark::io::read(name, &std::fs::read(root.join(path)).unwrap()).unwrap().mesh().clone();
    let opts = EmbedOptions { key: "k1".into(), message: "hex:0123456789abcdef".into(), ..Default::default() };
    let (positions, _) = meshmark::pipeline::embed_mesh(&raw, &opts).unwrap();
    (meshmark::mesh::RawMesh { positions, triangles: raw.triangles.clone() }, opts.message)
}

/// Reads a copy alone under key "k1", testing `message`.
fn read_alone(copy: &meshmark::mesh::RawMesh, message: &str) -> meshmark::pipeline::ExtractReport {
    let opts = ExtractOptions { key: "k1".into(), message: Some(message.into()), ..Default::default() };
    meshmark::pipeline::extract_mesh(copy, None, &opts).unwrap()
}

#[test]
fn simplified_copies_read_blind() {
    // A simplification gives the copy other patches and other bases, so the spectral blind layer
    // reads noise; the radial layer's vertices that the collapses kept still sit on their
    // lattices, and the centroid and the scale are integrals over the surface. By 30 % those
    // moved by about a lattice step on Spot and DamagedHelmet, and the frame is searched for.
    let cases = [
        ("meshes/fandisk.obj", 10.0),
        ("meshes/fandisk.obj", 30.0),
        ("meshes/spot.obj", 10.0),
        ("meshes/spot.obj", 30.0),
        ("assets/DamagedHelmet.glb", 10.0),
        ("assets/DamagedHelmet.glb", 30.0),
    ];
    for (path, percent) in cases {
        let (marked, message) = marked_fixture(path);
        let copy = meshmark::attack::apply("reorder", 0.0, &marked, 3).unwrap();
        let copy = meshmark::attack::apply("simplify", percent, &copy, 0).unwrap();
        let x = read_alone(&copy, &message);
        assert_eq!(
            (x.evidence.as_str(), x.bit_errors, x.detected),
            ("blind", Some(0), true),
            "{path} simplified {percent} %: {x:?}"
        );
    }
}

/// A bit of the radial layer whose eight keyed shells hold no vertex (Spot under the key below:
/// bit 55's shells all fall where the surface has none) has no radial evidence. The blind read
/// used to report the radial reading's 0 for it, one bit wrong at p 1e-56 (the CLI contract
/// check's rare failure); the bit now comes from the spectral reading of the copy as it is.
#[test]
fn a_radial_bit_without_vertices_is_read_from_the_spectral_layer() {
    let (key, payload) = ("fz1705x8", "5db12e2a465ee3fa");
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes/spot.obj");
    let src = std::fs::read(root).unwrap();
    let eo = EmbedOptions { key: key.into(), message: format!("hex:{payload}"), ..Default::default() };
    let (out, _) = embed_file("spot.obj", &src, &eo).unwrap();
    let written = meshmark::io::read("spot.obj", &out).unwrap();
    let model = meshmark::pipeline::prepare_original(written.mesh(), None).unwrap();
    let k = meshmark::schemes::key::Key::from_passphrase(key);
    let radial =
        meshmark::schemes::robust::radial::read(&k, &model.mesh.positions, &model.mesh.triangles, 0.5).unwrap();
    assert_eq!(radial.empty, 1 << (63 - 55), "the case this test is for: {radial:?}");
    let opts = ExtractOptions { key: key.into(), message: Some(format!("hex:{payload}")), ..Default::default() };
    let x = extract_file("spot.obj", &out, &opts).unwrap();
    assert_eq!((x.payload.as_str(), x.bit_errors, x.detected), (payload, Some(0), true), "{x:?}");
}

/// A read of the copy as it is ([`Search::AsIs`], what every place of a file with parts gets
/// before any is searched in full) is the full read's first candidate, at the same prior
/// weight: the same reading of an untouched copy, and no search for a smoothed one.
#[test]
fn a_read_as_is_is_the_first_candidate_of_the_full_search() {
    use meshmark::schemes::robust::blind::{read, Search};
    let key = meshmark::schemes::key::Key::from_passphrase("k1");
    let (marked, _) = marked_fixture("meshes/fandisk.obj");
    let smoothed = meshmark::attack::apply("smooth", 10.0, &marked, 0).unwrap();
    let reads = |copy: &meshmark::mesh::RawMesh| {
        let model = meshmark::pipeline::prepare_original(copy, None).unwrap();
        [Search::Full, Search::AsIs].map(|s| {
            let (r, level, ln_p) = read(&model, &key, &model.mesh.positions, s);
            (r.payload, level, ln_p)
        })
    };
    let [full, as_is] = reads(&marked);
    assert_eq!(full, as_is);
    assert!(full.2 < -46.0, "{full:?}");
    let [full, as_is] = reads(&smoothed);
    // The walk back finds the smoothed copy; as it is, it reads at chance.
    assert!(full.2 < -46.0 && as_is.2 > (1e-6f64).ln(), "{full:?} {as_is:?}");
}

/// A copy smoothed as a whole reads blind: the reader walks it back one smoothing step at a time
/// (docs/algorithm.md, reading a suspect alone). Before, a per-patch guess of what smoothing
/// shrinks read fandisk smoothed 5 times with 29–31 bits wrong, and DamagedHelmet, whose open
/// borders the benchmark's smoothing holds, with 29–37. Smoothed and then turned, DamagedHelmet
/// (mirror halves: a turn can reorder its patches) needs both the walk and the other patch orders
/// at each step; read in its own order only, it had 32–33 bits wrong. Rounding or noise after the
/// smoothing (the walk amplifies what it adds at high frequencies) leaves the read exact.
#[test]
fn smoothed_copies_read_blind() {
    // The smoothing, then what else happened to the copy (attack, level, seed).
    let cases = [
        ("meshes/fandisk.obj", 10, None),
        ("meshes/fandisk.obj", 30, None),
        ("meshes/fandisk.obj", 10, Some(("quantize", 12.0, 0))),
        ("meshes/fandisk.obj", 10, Some(("noise", 0.02, 1))),
        ("assets/DamagedHelmet.glb", 10, None),
        ("assets/DamagedHelmet.glb", 10, Some(("similarity", 0.0, 2))),
    ];
    for (path, iterations, then) in cases {
        let (marked, message) = marked_fixture(path);
        let mut smoothed = meshmark::attack::apply("smooth", iterations as f64, &marked, 0).unwrap();
        if let Some((attack, level, seed)) = then {
            smoothed = meshmark::attack::apply(attack, level, &smoothed, seed).unwrap();
        }
        let x = read_alone(&smoothed, &message);
        assert_eq!(
            (x.evidence.as_str(), x.bit_errors, x.detected),
            ("blind", Some(0), true),
            "{path} smoothed {iterations}, then {then:?}: {x:?}"
        );
    }
}

//! Resampling: an unattacked copy gives back the original positions with no erasures (also
//! renumbered, also after registration from a random pose); a cropped copy marks the cut-away
//! region as erasures and keeps the rest exact; remeshed copies resample close to the original.

mod common;
use common::*;
use meshmark::attack;
use meshmark::mesh::WeldedMesh;
use meshmark::numeric::random::Stream;
use meshmark::numeric::vec3::{dot, norm, sub};
use meshmark::verify::resample::{register_and_resample, resample, ResampleOptions, Source};

fn run(w: &WeldedMesh, suspect: &meshmark::mesh::RawMesh) -> meshmark::verify::resample::Resampled {
    resample(
        &w.positions,
        &w.triangles,
        &w.vertex_normals(),
        &suspect.positions,
        &suspect.triangles,
        &ResampleOptions::default(),
    )
    .unwrap()
}

#[test]
fn unattacked_copy_resamples_to_the_original() {
    for name in ["stanford-bunny.obj", "spot.obj", "fandisk.obj", "cow.obj"] {
        let w = welded(name);
        let diag = w.bbox_diagonal();
        let copy = attack::reorder::reorder(&as_raw(&w), 3);
        let r = run(&w, &copy);
        assert_eq!(r.erasures, 0, "{name}");
        assert!(r.found.iter().all(|&f| f));
        for i in 0..w.positions.len() {
            let e = norm(sub(r.positions[i], w.positions[i]));
            assert!(e <= 1e-9 * diag, "{name} vertex {i}: {e}");
            assert!(r.normal_offsets[i].abs() <= 1e-9 * diag);
        }
    }
}

#[test]
fn registered_copy_resamples_to_the_original() {
    for name in ["spot.obj", "fandisk.obj", "cow.obj"] {
        let w = welded(name);
        let diag = w.bbox_diagonal();
        let (moved, _) = attack::similarity::similarity(&as_raw(&w), 21);
        let moved = attack::reorder::reorder(&moved, 22);
        let (reg, r) = register_and_resample(&w, &moved, &ResampleOptions::default()).unwrap();
        assert!(reg.rms_percent < 1e-4);
        assert_eq!(r.erasures, 0, "{name}");
        let worst = (0..w.positions.len()).map(|i| norm(sub(r.positions[i], w.positions[i]))).fold(0.0, f64::max);
        // Registration is exact to about 1e-9 of the diagonal; folds can magnify that a little.
        assert!(worst <= 1e-6 * diag, "{name}: {}", worst / diag);
    }
}

#[test]
fn cropped_copy_marks_the_cut_away_region() {
    for (name, seed) in [("stanford-bunny.obj", 4), ("spot.obj", 5), ("fandisk.obj", 6)] {
        let w = welded(name);
        let diag = w.bbox_diagonal();
        let cropped = attack::crop::crop(&as_raw(&w), 30.0, seed).unwrap();
        let dir = Stream::from_u64(seed).unit_vector();
        let cut = cropped.positions.iter().map(|&p| dot(p, dir)).fold(f64::NEG_INFINITY, f64::max);
        let r = run(&w, &cropped);
        let margin = 0.03 * diag;
        let (mut far, mut far_erased, mut kept) = (0usize, 0usize, 0usize);
        for i in 0..w.positions.len() {
            let h = dot(w.positions[i], dir) - cut;
            if h > margin {
                far += 1;
                far_erased += usize::from(!r.found[i]);
            } else if h < -margin {
                kept += 1;
                assert!(r.found[i], "{name}: kept vertex {i} erased");
                assert!(norm(sub(r.positions[i], w.positions[i])) <= 1e-9 * diag);
            }
        }
        assert!(kept > 0 && far > 0);
        let share = far_erased as f64 / far as f64;
        assert!(share >= 0.98, "{name}: only {:.3} of the cut-away region erased", share);
        assert_eq!(r.erasures, r.found.iter().filter(|&&f| !f).count());
        assert!(r.sources.iter().zip(&r.found).all(|(s, &f)| (*s == Source::Erased) != f));
    }
}

#[test]
fn remeshed_copies_resample_near_the_original() {
    let w = welded("stanford-bunny.obj");
    let diag = w.bbox_diagonal();
    for (att, level, tol) in [
        ("simplify", 50.0, 0.002),
        ("simplify", 90.0, 0.006),
        ("subdivide-loop", 0.0, 0.002),
        ("subdivide-midpoint", 0.0, 1e-9),
    ] {
        let m = attack::apply(att, level, &as_raw(&w), 0).unwrap();
        let r = run(&w, &m);
        assert!(r.erasures <= w.positions.len() / 1000, "{att}: {}", r.erasures);
        let mut sq = 0.0;
        for i in 0..w.positions.len() {
            if r.found[i] {
                sq += norm(sub(r.positions[i], w.positions[i])).powi(2);
            }
        }
        let rms = (sq / w.positions.len() as f64).sqrt() / diag;
        assert!(rms <= tol, "{att} {level}: rms {rms}");
    }
}

#[test]
fn nothing_to_resample_from_is_all_erasures() {
    let w = welded("spot.obj");
    let r = resample(&w.positions, &w.triangles, &w.vertex_normals(), &[], &[], &ResampleOptions::default()).unwrap();
    assert_eq!(r.erasures, w.positions.len());
    assert_eq!(r.positions, w.positions);
    let opts = ResampleOptions::default();
    let normals = w.vertex_normals();
    assert!(resample(&w.positions, &w.triangles, &normals[1..], &w.positions, &w.triangles, &opts).is_err());
    assert!(resample(&w.positions, &w.triangles, &normals, &w.positions[..10], &w.triangles, &opts).is_err());
}

#[test]
fn a_simplification_that_keeps_vertices_is_read_at_them() {
    for name in ["spot.obj", "cow.obj", "fandisk.obj"] {
        let w = welded(name);
        let diag = w.bbox_diagonal();
        let normals = w.vertex_normals();
        // A mark-sized displacement along the normals, then a tool's simplification.
        let offset = |i: usize| 1e-4 * diag * ((i as f64) * 0.37).sin();
        let mut marked = as_raw(&w);
        for (i, p) in marked.positions.iter_mut().enumerate() {
            *p = [0, 1, 2].map(|k| p[k] + offset(i) * normals[i][k]);
        }
        let simplified = collapse_onto_kept(&marked, 4);
        let kept = simplified.positions.len();
        assert!(kept < w.positions.len() * 7 / 10, "{name}: {kept} of {} kept", w.positions.len());
        let r = run(&w, &simplified);
        let at_vertices = r.sources.iter().filter(|&&s| s == Source::Vertex).count();
        assert_eq!(at_vertices, kept, "{name}: every kept vertex is read where it is");
        assert_eq!(r.erasures, w.positions.len() - kept, "{name}: the rest are erasures");
        for i in (0..w.positions.len()).filter(|&i| r.found[i]) {
            assert!((r.normal_offsets[i] - offset(i)).abs() <= 1e-9 * diag, "{name} vertex {i}");
        }
    }
}

#[test]
fn a_simplification_that_places_vertices_is_resampled_on_its_surface() {
    let w = welded("spot.obj");
    let simplified = attack::simplify::simplify_share(&as_raw(&w), 50.0).unwrap();
    let r = run(&w, &simplified);
    assert!(r.sources.iter().all(|&s| s != Source::Vertex));
    assert!(r.erasures < w.positions.len() / 20, "{} erasures", r.erasures);
}

#[test]
fn a_simplification_that_keeps_half_its_vertices_is_also_read_at_those_alone() {
    let w = welded("cow.obj");
    let simplified = collapse_placing_half(&as_raw(&w), 4);
    let r = run(&w, &simplified);
    // The surface reading stays the first; the kept vertices alone are the second.
    assert!(r.sources.iter().all(|&s| s != Source::Vertex));
    let (positions, found) = r.kept_alone.expect("a second reading at the kept vertices");
    let at_vertices = found.iter().filter(|&&f| f).count();
    assert!(at_vertices * 2 > simplified.positions.len(), "{at_vertices} of {} read", simplified.positions.len());
    for i in (0..w.positions.len()).filter(|&i| found[i]) {
        assert!(simplified.positions.contains(&positions[i]), "vertex {i} is read at a suspect vertex");
    }
}

/// `original` marked at the default strength under `key` with `message`, and the options that
/// read that mark back against the original.
fn marked_with(
    original: &meshmark::mesh::RawMesh,
    key: &str,
    message: &str,
) -> (meshmark::mesh::RawMesh, meshmark::pipeline::ExtractOptions) {
    use meshmark::pipeline::{embed_mesh, EmbedOptions, ExtractOptions};
    let opts = EmbedOptions { key: key.into(), message: message.into(), ..Default::default() };
    let (positions, _) = embed_mesh(original, &opts).unwrap();
    let read = ExtractOptions { key: key.into(), message: Some(message.into()), ..Default::default() };
    (meshmark::mesh::RawMesh { positions, triangles: original.triangles.clone() }, read)
}

#[test]
fn a_mark_reads_against_the_original_after_a_simplification_that_places_half_the_vertices_it_keeps() {
    use meshmark::pipeline::extract_mesh;
    let original = load("Duck.glb");
    let (marked, read) = marked_with(&original, "kept vertices", "hex:5eed0fd0c0ffee11");
    let simplified = collapse_placing_half(&marked, 3);
    let report = extract_mesh(&simplified, Some(&original), &read).unwrap();
    assert!(report.detected && report.bit_errors == Some(0), "{report:?}");
    // Chosen among two readings under each of the Duck's two structures (it has a legacy one):
    // tracing pays for both choices.
    assert_eq!(report.soft.as_ref().map(|s| s.structures), Some(4));
}

#[test]
fn a_mark_reads_against_the_original_after_a_simplification_that_keeps_vertices() {
    use meshmark::pipeline::extract_mesh;
    let original = load("Duck.glb");
    let (marked, read) = marked_with(&original, "kept vertices", "hex:5eed0fd0c0ffee11");
    let simplified = collapse_onto_kept(&marked, 4);
    let before = WeldedMesh::weld(&original).unwrap().positions.len();
    assert!(simplified.positions.len() * 2 < before, "{} of {before} vertices kept", simplified.positions.len());
    let report = extract_mesh(&simplified, Some(&original), &read).unwrap();
    assert!(report.detected && report.bit_errors == Some(0), "{report:?}");
}

#[test]
fn a_mark_reads_against_the_original_after_heavy_smoothing_of_an_asset_with_open_borders() {
    // Before the resampling followed a smoothed copy's shape, DamagedHelmet (1,820 border edges)
    // smoothed 30 times read with about half its bits wrong, not detected: registration grew the
    // shrunken copy back and slid every hit along the smoothing's own displacement.
    use meshmark::pipeline::extract_mesh;
    let path = format!("{}/../tests/fixtures/assets/DamagedHelmet.glb", env!("CARGO_MANIFEST_DIR"));
    let original = meshmark::io::read("DamagedHelmet.glb", &std::fs::read(&path).unwrap()).unwrap().mesh().clone();
    let (marked, read) = marked_with(&original, "smoothed asset", "hex:0ddba11cafe5eed5");
    let smoothed = meshmark::attack::apply("smooth", 30.0, &marked, 1).unwrap();
    let report = extract_mesh(&smoothed, Some(&original), &read).unwrap();
    assert!(report.detected && report.bit_errors == Some(0), "{report:?}");
}

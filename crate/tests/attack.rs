//! The attack suite: counts, invariants and determinism of every attack (docs/attacks.md): the
//! simplifier hits its target, keeps the mesh manifold and flips no face; quantization lands on
//! the grid; smoothing holds the boundary; Loop subdivision keeps a closed mesh closed.

mod common;
use common::*;
use meshmark::attack::{self, STANDARD};
use meshmark::mesh::spatial::{closest_point_on_triangle, TriangleBvh};
use meshmark::mesh::EdgeTopology;
use meshmark::mesh::{RawMesh, WeldedMesh};
use meshmark::numeric::random::Stream;
use meshmark::numeric::vec3::{cross, dist2, dot, norm, sub};

fn boundary_edges(tris: &[[u32; 3]]) -> usize {
    let t = EdgeTopology::new(tris);
    (0..t.edges.len()).filter(|&e| t.faces_of(e).len() == 1).count()
}

/// Every edge has at most two faces, and two faces on an edge traverse it in opposite
/// directions (consistently oriented, manifold).
fn assert_manifold_oriented(tris: &[[u32; 3]], what: &str) {
    let mut directed: Vec<(u32, u32)> = Vec::with_capacity(tris.len() * 3);
    for t in tris {
        for k in 0..3 {
            directed.push((t[k], t[(k + 1) % 3]));
        }
    }
    directed.sort_unstable();
    let n = directed.len();
    directed.dedup();
    assert_eq!(directed.len(), n, "{what}: a directed edge is used twice");
    let topo = EdgeTopology::new(tris);
    assert!((0..topo.edges.len()).all(|e| topo.faces_of(e).len() <= 2), "{what}: non-manifold edge");
}

#[test]
fn every_standard_attack_runs_and_is_deterministic() {
    let raw = load("spot.obj");
    for spec in STANDARD {
        for &level in spec.levels {
            let a = attack::apply(spec.name, level, &raw, 17).unwrap();
            let b = attack::apply(spec.name, level, &raw, 17).unwrap();
            assert_eq!(a, b, "{} {level}", spec.name);
            a.validate().unwrap();
            assert!(!a.triangles.is_empty());
        }
    }
    for name in ["reorder", "similarity", "noise", "crop", "combined"] {
        let level = if name == "noise" {
            0.3
        } else if name == "crop" {
            30.0
        } else {
            0.0
        };
        let a = attack::apply(name, level, &raw, 1).unwrap();
        let b = attack::apply(name, level, &raw, 2).unwrap();
        assert_ne!(a, b, "{name}: seeds should matter");
    }
    assert_eq!(attack::names().len(), 10);
}

#[test]
fn reorder_permutes_without_changing_the_surface() {
    let raw = load("fandisk.obj");
    let r = attack::reorder::reorder(&raw, 8);
    assert_eq!(r.positions.len(), raw.positions.len());
    assert_eq!(r.triangles.len(), raw.triangles.len());
    assert_ne!(r.positions, raw.positions);
    let (a, b) = (WeldedMesh::weld(&raw).unwrap(), WeldedMesh::weld(&r).unwrap());
    assert_eq!(a.positions, b.positions);
    assert_eq!(a.triangles, b.triangles);
}

#[test]
fn similarity_applies_the_reported_transform() {
    let raw = load("cow.obj");
    let (out, s) = attack::similarity::similarity(&raw, 4);
    assert_eq!(out.triangles, raw.triangles);
    assert!(s.scale >= 0.5 && s.scale < 2.0);
    for (p, q) in raw.positions.iter().zip(&out.positions) {
        assert_eq!(s.apply(*p), *q);
    }
    let (i, j) = (0, raw.positions.len() / 2);
    let ratio = dist2(out.positions[i], out.positions[j]).sqrt() / dist2(raw.positions[i], raw.positions[j]).sqrt();
    assert!((ratio - s.scale).abs() < 1e-12);
}

#[test]
fn noise_stays_within_its_amplitude() {
    let raw = load("spot.obj");
    let dbar = attack::noise::mean_centroid_distance(&WeldedMesh::weld(&raw).unwrap().positions);
    for a in [0.05, 0.5] {
        let out = attack::noise::noise(&raw, a, 3).unwrap();
        assert_eq!(out.triangles, raw.triangles);
        let amp = a / 100.0 * dbar;
        let mut biggest: f64 = 0.0;
        for (p, q) in raw.positions.iter().zip(&out.positions) {
            for k in 0..3 {
                let d = (q[k] - p[k]).abs();
                assert!(d <= amp * (1.0 + 1e-12));
                biggest = biggest.max(d);
            }
        }
        assert!(biggest > 0.99 * amp);
    }
}

#[test]
fn smoothing_holds_boundary_vertices() {
    let w = welded("stanford-bunny.obj");
    let raw = as_raw(&w);
    let fixed = EdgeTopology::new(&w.triangles).boundary_vertices(w.positions.len());
    assert!(fixed.iter().any(|&b| b), "the bunny has holes");
    let out = attack::smooth::smooth(&raw, 10).unwrap();
    let mut moved = 0;
    for (i, &f) in fixed.iter().enumerate() {
        if f {
            assert_eq!(out.positions[i], w.positions[i]);
        } else if out.positions[i] != w.positions[i] {
            moved += 1;
        }
    }
    assert!(moved as f64 > 0.99 * fixed.iter().filter(|&&b| !b).count() as f64);
    assert_eq!(attack::smooth::smooth(&raw, 0).unwrap(), raw);
    // Smoothing shrinks: the mean distance to the centroid goes down.
    let spread = |p: &[[f64; 3]]| {
        let n = p.len() as f64;
        let c = p.iter().fold([0.0; 3], |a, q| [a[0] + q[0] / n, a[1] + q[1] / n, a[2] + q[2] / n]);
        p.iter().map(|&q| norm(sub(q, c))).sum::<f64>() / n
    };
    assert!(spread(&out.positions) < spread(&w.positions));
}

#[test]
fn quantization_lands_on_the_grid() {
    let raw = load("fandisk.obj");
    let w = WeldedMesh::weld(&raw).unwrap();
    let (lo, hi) = meshmark::numeric::minmax::bounds(&w.positions);
    for bits in [7u32, 9, 11] {
        let out = attack::quantize::quantize(&raw, bits).unwrap();
        assert_eq!(out.triangles, raw.triangles);
        let steps = ((1u64 << bits) - 1) as f64;
        for k in 0..3 {
            let step = (hi[k] - lo[k]) / steps;
            let mut levels: Vec<i64> = Vec::new();
            for (p, q) in raw.positions.iter().zip(&out.positions) {
                let l = (q[k] - lo[k]) / step;
                assert!((l - l.round()).abs() < 1e-6, "off the grid");
                assert!(l.round() >= 0.0 && l.round() <= steps);
                assert!((q[k] - p[k]).abs() <= 0.5 * step * (1.0 + 1e-9));
                levels.push(l.round() as i64);
            }
            levels.sort_unstable();
            levels.dedup();
            assert!(levels.len() <= 1 << bits);
            assert!(levels.contains(&0) && levels.contains(&(steps as i64)));
        }
    }
}

#[test]
fn midpoint_subdivision_splits_every_edge_in_place() {
    let w = welded("spot.obj");
    let out = attack::subdivide::midpoint(&as_raw(&w)).unwrap();
    let topo = EdgeTopology::new(&w.triangles);
    let n = w.positions.len();
    assert_eq!(out.positions.len(), n + topo.edges.len());
    assert_eq!(out.triangles.len(), 4 * w.triangles.len());
    assert_eq!(&out.positions[..n], &w.positions[..]);
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        let (p, q) = (w.positions[a as usize], w.positions[b as usize]);
        let m = out.positions[n + e];
        for k in 0..3 {
            assert_eq!(m[k], 0.5 * (p[k] + q[k]));
        }
    }
    assert_manifold_oriented(&out.triangles, "midpoint");
    assert_eq!(boundary_edges(&out.triangles), 0);
}

#[test]
fn loop_subdivision_keeps_closed_meshes_closed_and_boundaries_on_their_curve() {
    // A regular tetrahedron: valence 3 everywhere, β = 3/16.
    let tet = RawMesh {
        positions: vec![[1., 1., 1.], [1., -1., -1.], [-1., 1., -1.], [-1., -1., 1.]],
        triangles: vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    };
    let out = attack::subdivide::loop_subdivide(&tet).unwrap();
    assert_eq!(out.positions.len(), 4 + 6);
    assert_eq!(out.triangles.len(), 16);
    assert_manifold_oriented(&out.triangles, "tet");
    assert_eq!(boundary_edges(&out.triangles), 0);
    let w = WeldedMesh::weld(&tet).unwrap();
    for (i, v) in w.positions.iter().enumerate() {
        // (1 − 3β)·v + β·(sum of the other three) = (7/16)·v − (3/16)·v since they sum to −v.
        let expect = v.map(|c| c * (7.0 / 16.0 - 3.0 / 16.0));
        for (o, e) in out.positions[i].iter().zip(expect) {
            assert!((o - e).abs() < 1e-15);
        }
    }
    for name in ["spot.obj", "fandisk.obj"] {
        let w = welded(name);
        assert_eq!(boundary_edges(&w.triangles), 0, "{name} is closed");
        let out = attack::subdivide::loop_subdivide(&as_raw(&w)).unwrap();
        assert_eq!(out.triangles.len(), 4 * w.triangles.len());
        assert_eq!(boundary_edges(&out.triangles), 0, "{name}: Loop opened the mesh");
        assert_manifold_oriented(&out.triangles, name);
    }
    // An open mesh: boundary edges double, new boundary vertices are midpoints, and boundary
    // vertices use the 3/4, 1/8, 1/8 rule.
    let w = welded("stanford-bunny.obj");
    let out = attack::subdivide::loop_subdivide(&as_raw(&w)).unwrap();
    assert_eq!(boundary_edges(&out.triangles), 2 * boundary_edges(&w.triangles));
    let topo = EdgeTopology::new(&w.triangles);
    let n = w.positions.len();
    let mut bnb: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (e, &[a, b]) in topo.edges.iter().enumerate() {
        if topo.faces_of(e).len() == 1 {
            let (p, q) = (w.positions[a as usize], w.positions[b as usize]);
            let m = out.positions[n + e];
            for k in 0..3 {
                assert_eq!(m[k], 0.5 * (p[k] + q[k]));
            }
            bnb[a as usize].push(b);
            bnb[b as usize].push(a);
        }
    }
    for (i, nb) in bnb.iter().enumerate() {
        if nb.len() == 2 {
            let (v, x, y) = (w.positions[i], w.positions[nb[0] as usize], w.positions[nb[1] as usize]);
            for k in 0..3 {
                let e = 0.75 * v[k] + 0.125 * (x[k] + y[k]);
                assert!((out.positions[i][k] - e).abs() < 1e-15);
            }
        }
    }
}

/// Checks one simplification result: target, manifoldness, no degenerate or flipped faces.
fn check_simplified(w: &WeldedMesh, bvh: &TriangleBvh, share: f64, name: &str) {
    let f0 = w.triangles.len();
    let target = ((1.0 - share / 100.0) * f0 as f64).round() as usize;
    let (out, origin) = attack::simplify::simplify_tracked(&w.positions, &w.triangles, target);
    let what = format!("{name} {share}%");
    let miss = (out.triangles.len() as f64 - target as f64).abs() / f0 as f64;
    assert!(miss <= 0.01, "{what}: {} faces for target {target}", out.triangles.len());
    assert_eq!(origin.len(), out.triangles.len());
    assert_manifold_oriented(&out.triangles, &what);
    let mut sorted: Vec<[u32; 3]> = out
        .triangles
        .iter()
        .map(|t| {
            let mut s = *t;
            s.sort_unstable();
            s
        })
        .collect();
    sorted.sort_unstable();
    let n = sorted.len();
    sorted.dedup();
    assert_eq!(sorted.len(), n, "{what}: duplicate face");
    let mut used = vec![false; out.positions.len()];
    let diag = w.bbox_diagonal();
    for (t, &src) in out.triangles.iter().zip(&origin) {
        let [a, b, c] = t.map(|i| out.positions[i as usize]);
        for &i in t {
            used[i as usize] = true;
        }
        let nrm = cross(sub(b, a), sub(c, a));
        assert!(norm(nrm) > 0.0, "{what}: degenerate face");
        // No face turned over against the face it descends from ...
        let [p, q, r] = w.triangles[src as usize].map(|i| w.positions[i as usize]);
        assert!(dot(nrm, cross(sub(q, p), sub(r, p))) > 0.0, "{what}: flipped face");
        // ... nor against the original surface it lies on: the nearest original face, or (in a
        // fold or a thin part, where the nearest face may be the other side) an original face
        // of the same orientation within a fraction of the face's size or 1 % of the diagonal
        // (about the surface deviation of a 90 % simplification of the thin-legged cow).
        let cen = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
        let h = bvh.closest_point(cen).unwrap();
        let [p, q, r] = w.triangles[h.triangle as usize].map(|i| w.positions[i as usize]);
        if dot(nrm, cross(sub(q, p), sub(r, p))) <= 0.0 {
            let agreeing = w
                .triangles
                .iter()
                .filter_map(|t| {
                    let [p, q, r] = t.map(|i| w.positions[i as usize]);
                    (dot(nrm, cross(sub(q, p), sub(r, p))) > 0.0)
                        .then(|| dist2(closest_point_on_triangle(cen, p, q, r), cen))
                })
                .fold(f64::INFINITY, f64::min);
            let edge = [norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))].into_iter().fold(0.0, f64::max);
            assert!(
                agreeing.sqrt() < (0.01 * diag).max(0.25 * edge),
                "{what}: face faces away from the surface (same-side surface {:.3} % away, face {:.3} %)",
                agreeing.sqrt() / diag * 100.0,
                edge / diag * 100.0
            );
        }
    }
    assert!(used.iter().all(|&u| u), "{what}: unreferenced vertex");
}

#[test]
fn simplification_hits_its_target_without_flips() {
    for name in ["spot.obj", "fandisk.obj", "cow.obj"] {
        let w = welded(name);
        let bvh = TriangleBvh::new(&w.positions, &w.triangles);
        for share in [10.0, 30.0, 50.0, 70.0, 90.0] {
            check_simplified(&w, &bvh, share, name);
        }
    }
    let w = welded("stanford-bunny.obj");
    let bvh = TriangleBvh::new(&w.positions, &w.triangles);
    for share in [50.0, 90.0] {
        check_simplified(&w, &bvh, share, "bunny");
    }
    // The boundary survives: the bunny's holes keep (roughly) their outline.
    let out = attack::simplify::simplify_share(&as_raw(&w), 50.0).unwrap();
    assert!(boundary_edges(&out.triangles) > 0);
}

#[test]
fn simplification_of_a_flat_grid_stays_flat_and_inside() {
    let n = 30usize;
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            positions.push([i as f64, j as f64, 0.0]);
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let v = (j * (n + 1) + i) as u32;
            let w = (n + 1) as u32;
            triangles.push([v, v + 1, v + w + 1]);
            triangles.push([v, v + w + 1, v + w]);
        }
    }
    let raw = RawMesh { positions, triangles };
    let out = attack::simplify::simplify_share(&raw, 80.0).unwrap();
    let target = (0.2 * raw.triangles.len() as f64).round() as usize;
    assert!(out.triangles.len().abs_diff(target) <= raw.triangles.len() / 100);
    for p in &out.positions {
        assert!(p[2].abs() < 1e-12);
        assert!(p[0] >= -1e-9 && p[0] <= n as f64 + 1e-9 && p[1] >= -1e-9 && p[1] <= n as f64 + 1e-9);
    }
    // The four corners are kept where they are.
    for c in [[0.0, 0.0], [n as f64, 0.0], [0.0, n as f64], [n as f64, n as f64]] {
        assert!(out.positions.iter().any(|p| (p[0] - c[0]).abs() < 1e-9 && (p[1] - c[1]).abs() < 1e-9));
    }
}

#[test]
fn cropping_cuts_by_a_plane() {
    let raw = load("stanford-bunny.obj");
    let w = WeldedMesh::weld(&raw).unwrap();
    let n = w.positions.len();
    for (share, seed) in [(10.0, 1u64), (30.0, 2), (50.0, 3)] {
        let out = attack::crop::crop(&raw, share, seed).unwrap();
        let dir = Stream::from_u64(seed).unit_vector();
        let mut proj: Vec<f64> = w.positions.iter().map(|&p| dot(p, dir)).collect();
        proj.sort_by(|a, b| b.total_cmp(a));
        let cut = ((share / 100.0) * n as f64).round() as usize;
        let threshold = proj[cut - 1];
        for p in &out.positions {
            assert!(dot(*p, dir) <= threshold);
        }
        let removed = (n - out.positions.len()) as f64 / n as f64 * 100.0;
        assert!(removed >= share - 0.01 && removed <= share + 1.0, "{share}: {removed}");
        // Faces are a subset of the input's, on the kept vertices.
        let wo = WeldedMesh::weld(&out).unwrap();
        assert_eq!(wo.positions.len(), out.positions.len());
        let faces_in: std::collections::BTreeSet<[u64; 9]> = w.triangles.iter().map(|t| key(&w.positions, t)).collect();
        assert!(out.triangles.iter().all(|t| faces_in.contains(&key(&out.positions, t))));
    }
}

fn key(p: &[[f64; 3]], t: &[u32; 3]) -> [u64; 9] {
    let mut c = t.map(|i| p[i as usize].map(|x| x.to_bits()));
    // Rotate so the smallest corner is first (orientation kept).
    let m = (0..3).min_by_key(|&k| c[k]).unwrap();
    c.rotate_left(m);
    [c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2], c[2][0], c[2][1], c[2][2]]
}

#[test]
fn combined_attack_simplifies_crops_and_moves() {
    let raw = load("fandisk.obj");
    let w = WeldedMesh::weld(&raw).unwrap();
    let out = attack::combined(&raw, 5).unwrap();
    let f = out.triangles.len() as f64 / w.triangles.len() as f64;
    assert!(f > 0.25 && f < 0.45, "{f}");
    let v = out.positions.len() as f64 / (0.5 * w.positions.len() as f64);
    assert!(v > 0.6 && v < 0.75, "{v}");
    assert_eq!(attack::apply("combined", 0.0, &raw, 5).unwrap(), out);
}

//! Spatial indexes against brute force: the kd-tree (nearest, k nearest, bounded) and the
//! triangle BVH (closest point, line query) on random data and real meshes, including ties,
//! degenerate inputs and a million triangles.

mod common;
use common::*;
use meshmark::mesh::spatial::{closest_point_on_triangle, line_triangle, KdTree, TriangleBvh};
use meshmark::numeric::vec3::{dist2, dot, sub};

fn brute_nearest(points: &[[f64; 3]], q: [f64; 3]) -> (usize, f64) {
    let mut best = (usize::MAX, f64::INFINITY);
    for (i, &p) in points.iter().enumerate() {
        let d = dist2(p, q);
        if d < best.1 {
            best = (i, d);
        }
    }
    best
}

fn brute_k(points: &[[f64; 3]], q: [f64; 3], k: usize) -> Vec<(usize, f64)> {
    let mut all: Vec<(usize, f64)> = points.iter().enumerate().map(|(i, &p)| (i, dist2(p, q))).collect();
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all.truncate(k);
    all
}

#[test]
fn kd_tree_matches_brute_force_on_random_points() {
    let mut rng = TestRng(0x1234_5678);
    let points: Vec<[f64; 3]> = (0..3000).map(|_| rng.point(-1.0, 1.0)).collect();
    let kd = KdTree::new(&points);
    assert_eq!(kd.len(), 3000);
    for i in 0..500 {
        // Inside, near the boundary and far outside the cloud.
        let spread = [0.5, 1.2, 6.0][i % 3];
        let q = rng.point(-spread, spread);
        assert_eq!(kd.nearest(q).unwrap(), brute_nearest(&points, q));
        for k in [1, 5, 17] {
            assert_eq!(kd.k_nearest(q, k), brute_k(&points, q, k));
        }
        let (id, d) = brute_nearest(&points, q);
        assert_eq!(kd.nearest_within(q, d), Some((id, d)));
        assert_eq!(kd.nearest_within(q, d * 0.999), None);
    }
    for (i, &p) in points.iter().enumerate().step_by(97) {
        assert_eq!(kd.point(i), p);
        assert_eq!(kd.nearest(p), Some((i, 0.0)));
    }
}

#[test]
fn kd_tree_matches_brute_force_on_mesh_vertices() {
    let w = welded("fandisk.obj");
    let kd = KdTree::new(&w.positions);
    let d = w.bbox_diagonal();
    let mut rng = TestRng(99);
    for i in 0..400 {
        let p = w.positions[(i * 13) % w.positions.len()];
        let o = rng.point(-0.02 * d, 0.02 * d);
        let q = [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
        assert_eq!(kd.nearest(q).unwrap(), brute_nearest(&w.positions, q));
        assert_eq!(kd.k_nearest(q, 8), brute_k(&w.positions, q, 8));
    }
}

#[test]
fn kd_tree_breaks_ties_by_index() {
    // Many copies of few points on a lattice: every query has exact ties.
    let mut points = Vec::new();
    for _copy in 0..7 {
        for x in 0..5 {
            for y in 0..5 {
                points.push([x as f64, y as f64, 0.0]);
            }
        }
    }
    let kd = KdTree::new(&points);
    let q = [2.5, 2.5, 0.0];
    let (id, d) = kd.nearest(q).unwrap();
    assert_eq!(d, 0.5);
    assert_eq!(id, brute_k(&points, q, 1)[0].0);
    assert_eq!(kd.k_nearest(q, 40), brute_k(&points, q, 40));
    assert!(KdTree::new(&[]).nearest(q).is_none());
    assert!(KdTree::new(&[]).k_nearest(q, 3).is_empty());
}

fn brute_closest(pos: &[[f64; 3]], tris: &[[u32; 3]], p: [f64; 3]) -> (u32, f64) {
    let mut best = (u32::MAX, f64::INFINITY);
    for (f, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        let d = dist2(closest_point_on_triangle(p, a, b, c), p);
        if d < best.1 {
            best = (f as u32, d);
        }
    }
    best
}

fn brute_line(pos: &[[f64; 3]], tris: &[[u32; 3]], o: [f64; 3], d: [f64; 3], max_t: f64) -> Option<(u32, f64)> {
    let mut best: Option<(u32, f64)> = None;
    for (f, t) in tris.iter().enumerate() {
        let [a, b, c] = t.map(|i| pos[i as usize]);
        if let Some(h) = line_triangle(o, d, a, b, c) {
            if h.abs() <= max_t && best.is_none_or(|(_, bt)| h.abs() < bt.abs()) {
                best = Some((f as u32, h));
            }
        }
    }
    best
}

fn random_soup(rng: &mut TestRng, n: usize) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for f in 0..n {
        let c = rng.point(-1.0, 1.0);
        let size = if f % 10 == 0 { 0.8 } else { 0.1 };
        for _ in 0..3 {
            let o = rng.point(-size, size);
            pos.push([c[0] + o[0], c[1] + o[1], c[2] + o[2]]);
        }
        let b = 3 * f as u32;
        tris.push([b, b + 1, b + 2]);
    }
    (pos, tris)
}

#[test]
fn bvh_closest_point_matches_brute_force() {
    let mut rng = TestRng(42);
    let (pos, tris) = random_soup(&mut rng, 600);
    let spot = welded("spot.obj");
    for (pos, tris, scale) in [(pos, tris, 1.0), (spot.positions.clone(), spot.triangles.clone(), spot.bbox_diagonal())]
    {
        let bvh = TriangleBvh::new(&pos, &tris);
        assert_eq!(bvh.len(), tris.len());
        for i in 0..300 {
            let spread = [0.1, 0.6, 3.0][i % 3] * scale;
            let base = pos[(i * 7) % pos.len()];
            let o = rng.point(-spread, spread);
            let q = [base[0] + o[0], base[1] + o[1], base[2] + o[2]];
            let h = bvh.closest_point(q).unwrap();
            let (bt, bd) = brute_closest(&pos, &tris, q);
            // Same function, strict pruning: the lexicographic minimum exactly.
            assert_eq!((h.triangle, h.distance2), (bt, bd));
            assert!((dist2(h.point, q) - bd).abs() <= 1e-12 * scale * scale);
            assert_eq!(bvh.closest_point_within(q, bd), Some(h));
            assert_eq!(bvh.closest_point_within(q, bd * 0.999), None);
        }
    }
}

#[test]
fn bvh_line_query_matches_brute_force() {
    let mut rng = TestRng(7);
    let (pos, tris) = random_soup(&mut rng, 600);
    let bunny = welded("stanford-bunny.obj");
    let normals = bunny.vertex_normals();
    let bvh = TriangleBvh::new(&pos, &tris);
    for _ in 0..300 {
        let o = rng.point(-1.5, 1.5);
        let d = rng.point(-1.0, 1.0);
        for max_t in [0.1, 0.5, 5.0] {
            let h = bvh.line_nearest(o, d, max_t);
            let b = brute_line(&pos, &tris, o, d, max_t);
            assert_eq!(h.map(|h| (h.triangle, h.t)), b);
            if let Some(h) = h {
                let expect = [o[0] + h.t * d[0], o[1] + h.t * d[1], o[2] + h.t * d[2]];
                assert_eq!(h.point, expect);
            }
        }
    }
    // Real mesh: lines along vertex normals from slightly displaced vertices.
    let bvh = TriangleBvh::new(&bunny.positions, &bunny.triangles);
    let diag = bunny.bbox_diagonal();
    for i in (0..bunny.positions.len()).step_by(1201) {
        let p = bunny.positions[i];
        let n = normals[i];
        let o = [p[0] + 1e-3 * diag * n[0], p[1], p[2]];
        let h = bvh.line_nearest(o, n, 0.02 * diag);
        let b = brute_line(&bunny.positions, &bunny.triangles, o, n, 0.02 * diag);
        assert_eq!(h.map(|h| (h.triangle, h.t)), b);
        // The vertex itself lies on the surface: the line from it hits at t = 0.
        let h0 = bvh.line_nearest(p, n, 0.02 * diag).unwrap();
        assert!(h0.t.abs() <= 1e-12 * diag);
    }
}

#[test]
fn bvh_filtered_line_query_skips_rejected_hits() {
    // Two parallel unit squares at z = 0 and z = 1.
    let pos = vec![
        [0., 0., 0.],
        [1., 0., 0.],
        [1., 1., 0.],
        [0., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [1., 1., 1.],
        [0., 1., 1.],
    ];
    let tris = vec![[0, 1, 2], [0, 2, 3], [4, 5, 6], [4, 6, 7]];
    let bvh = TriangleBvh::new(&pos, &tris);
    let o = [0.3, 0.6, 0.4];
    let h = bvh.line_nearest(o, [0., 0., 1.], 2.0).unwrap();
    assert!(h.triangle < 2 && (h.t + 0.4).abs() < 1e-15);
    let h = bvh.line_nearest_filtered(o, [0., 0., 1.], 2.0, |t, _| t >= 2).unwrap();
    assert!(h.triangle >= 2 && (h.t - 0.6).abs() < 1e-15);
    assert!(bvh.line_nearest_filtered(o, [0., 0., 1.], 0.5, |t, _| t >= 2).is_none());
    assert!(bvh.line_nearest(o, [0., 0., 0.], 2.0).is_none());
    assert!(TriangleBvh::new(&[], &[]).closest_point(o).is_none());
}

#[test]
fn bvh_handles_degenerate_and_huge_inputs() {
    // Identical triangles (all centroids equal) and exponentially spaced ones (SAH peels off
    // one at a time): depth stays bounded and queries work.
    let mut pos = Vec::new();
    let mut tris = Vec::new();
    for i in 0..20_000u32 {
        pos.extend([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]);
        tris.push([3 * i, 3 * i + 1, 3 * i + 2]);
    }
    for i in 0..2000u32 {
        let x = 1.01f64.powi(i as i32);
        let b = pos.len() as u32;
        pos.extend([[x, 5., 0.], [x, 5.5, 0.], [x, 5., 0.5]]);
        tris.push([b, b + 1, b + 2]);
    }
    let bvh = TriangleBvh::new(&pos, &tris);
    assert!(bvh.depth() <= 64, "depth {}", bvh.depth());
    let h = bvh.closest_point([0.2, 0.2, 1.0]).unwrap();
    assert_eq!(h.triangle, 0);
    assert_eq!(h.distance2, 1.0);

    // A million triangles (a 500 × 1000 grid of quads), queried from both sides.
    let (nx, ny) = (501usize, 1001usize);
    let mut pos = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (i as f64 / 500.0, j as f64 / 500.0);
            pos.push([x, y, 0.05 * (7.0 * x).sin() * (3.0 * y).cos()]);
        }
    }
    let mut tris = Vec::with_capacity(1_000_000);
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let v = (j * nx + i) as u32;
            let w = nx as u32;
            tris.push([v, v + 1, v + w + 1]);
            tris.push([v, v + w + 1, v + w]);
        }
    }
    assert_eq!(tris.len(), 1_000_000);
    let bvh = TriangleBvh::new(&pos, &tris);
    assert!(bvh.depth() <= 64, "depth {}", bvh.depth());
    let mut rng = TestRng(5);
    for _ in 0..200 {
        let q = [rng.next(), 2.0 * rng.next(), rng.next() - 0.5];
        let h = bvh.closest_point(q).unwrap();
        assert!(h.distance2 <= (q[2].abs() + 0.05).powi(2));
        let l = bvh.line_nearest(q, [0., 0., 1.], 1.0).unwrap();
        let n = sub(l.point, q);
        assert!(dot(n, n) >= h.distance2 - 1e-15);
    }
}

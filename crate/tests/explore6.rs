mod common;
use common::*;
use meshmark::attack;
use meshmark::mesh::*;
use meshmark::spatial::{closest_point_on_triangle, TriangleBvh};

#[test]
#[ignore]
fn explore6() {
    let w = welded("cow.obj");
    let bvh = TriangleBvh::new(&w.positions, &w.triangles);
    let d = w.bbox_diagonal();
    for share in [10.0, 50.0] {
        let target0 = ((1.0 - share / 100.0) * w.triangles.len() as f64).round() as usize;
        let (m, _) = attack::simplify::simplify_tracked(&w.positions, &w.triangles, target0);
        for tri in &m.triangles {
            let [a, b, c] = tri.map(|i| m.positions[i as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let cen = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
            let h = bvh.closest_point(cen).unwrap();
            let t0 = w.triangles[h.triangle as usize];
            let [p, q, r] = t0.map(|i| w.positions[i as usize]);
            let n0 = cross(sub(q, p), sub(r, p));
            if dot(n, n0) < 0.0 {
                // nearest agreeing face
                let mut best = f64::INFINITY;
                for t in &w.triangles {
                    let [p, q, r] = t.map(|i| w.positions[i as usize]);
                    if dot(cross(sub(q, p), sub(r, p)), n) > 0.0 {
                        let x = closest_point_on_triangle(cen, p, q, r);
                        best = best.min(norm(sub(x, cen)));
                    }
                }
                println!("{share}: flipped-looking face: dist to nearest {:.5}% of diag, to nearest agreeing {:.5}%, edge {:.4}%", h.distance2.sqrt() / d * 100.0, best / d * 100.0, norm(sub(b, a)) / d * 100.0);
            }
        }
    }
}

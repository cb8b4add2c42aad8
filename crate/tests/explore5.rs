mod common;
use common::*;
use meshmark::attack::{self, EdgeTopology};
use meshmark::mesh::*;
use meshmark::spatial::TriangleBvh;

#[test]
#[ignore]
fn explore5() {
    for name in ["spot.obj", "fandisk.obj", "cow.obj", "stanford-bunny.obj"] {
        let w = welded(name);
        let raw = as_raw(&w);
        let bvh = TriangleBvh::new(&w.positions, &w.triangles);
        let topo0 = EdgeTopology::new(&w.triangles);
        let nm0 = (0..topo0.edges.len()).filter(|&e| topo0.faces_of(e).len() > 2).count();
        for share in [10.0, 50.0, 90.0] {
            let t = cpu_seconds();
            let target0 = ((1.0 - share / 100.0) * w.triangles.len() as f64).round() as usize;
            let (m, origin) = attack::simplify::simplify_tracked(&w.positions, &w.triangles, target0);
            let dt = cpu_seconds() - t;
            let srcflip = m
                .triangles
                .iter()
                .zip(&origin)
                .filter(|(t, &o)| {
                    let [a, b, c] = t.map(|i| m.positions[i as usize]);
                    let [p, q, r] = w.triangles[o as usize].map(|i| w.positions[i as usize]);
                    dot(cross(sub(b, a), sub(c, a)), cross(sub(q, p), sub(r, p))) <= 0.0
                })
                .count();
            let target = ((1.0 - share / 100.0) * w.triangles.len() as f64).round() as i64;
            let mut flipped = 0;
            let mut bad = 0;
            for tri in &m.triangles {
                let [a, b, c] = tri.map(|i| m.positions[i as usize]);
                let n = cross(sub(b, a), sub(c, a));
                let cen = [(a[0] + b[0] + c[0]) / 3.0, (a[1] + b[1] + c[1]) / 3.0, (a[2] + b[2] + c[2]) / 3.0];
                let h = bvh.closest_point(cen).unwrap();
                let t0 = w.triangles[h.triangle as usize];
                let [p, q, r] = t0.map(|i| w.positions[i as usize]);
                let n0 = cross(sub(q, p), sub(r, p));
                let c = dot(n, n0) / (norm(n) * norm(n0));
                if c < 0.0 {
                    flipped += 1;
                }
                if c < -0.5 {
                    bad += 1;
                }
            }
            let topo = EdgeTopology::new(&m.triangles);
            let nm = (0..topo.edges.len()).filter(|&e| topo.faces_of(e).len() > 2).count();
            let wm = WeldedMesh::weld(&m).unwrap();
            println!("{name} {share}%: faces {} target {target} (diff {}) cpu {:.0}ms flipped(<0) {flipped} (<-0.5) {bad} nonmanifold edges {nm} (input {nm0}) welded faces {} srcflip {srcflip}", m.triangles.len(), m.triangles.len() as i64 - target, dt * 1000.0, wm.triangles.len());
        }
    }
}

mod common;
use common::*;
use meshmark::attack;
use meshmark::register::{Reference, RegisterOptions};
use meshmark::resample::{resample, ResampleOptions};
use meshmark::spatial::TriangleBvh;

fn cpu<T>(label: &str, reps: usize, mut f: impl FnMut() -> T) -> T {
    let t = cpu_seconds();
    let mut out = None;
    for _ in 0..reps {
        out = Some(f());
    }
    println!("{label}: {:.1} ms cpu", (cpu_seconds() - t) * 1000.0 / reps as f64);
    out.unwrap()
}

#[test]
#[ignore]
fn explore_prof() {
    let w = welded("stanford-bunny.obj");
    let raw = as_raw(&w);
    let _ = cpu("bvh build", 5, || TriangleBvh::new(&w.positions, &w.triangles));
    let reference = cpu("reference", 5, || Reference::new(&w.positions, &w.triangles).unwrap());
    let normals = cpu("normals", 5, || w.vertex_normals());
    for (att, lvl) in [("none", 0.0), ("noise", 0.5), ("simplify", 90.0), ("crop", 50.0), ("subdivide-loop", 0.0)] {
        let m = if att == "none" { raw.clone() } else { attack::apply(att, lvl, &raw, 1).unwrap() };
        let (m, _) = attack::similarity::similarity(&m, 5);
        let reg =
            cpu(&format!("{att} register"), 3, || reference.register_mesh(&m, &RegisterOptions::default()).unwrap());
        let moved: Vec<[f64; 3]> = m.positions.iter().map(|&p| reg.transform.apply(p)).collect();
        let _ = cpu(&format!("{att} suspect bvh"), 3, || TriangleBvh::new(&moved, &m.triangles));
        let _ = cpu(&format!("{att} resample"), 3, || {
            resample(&w.positions, &w.triangles, &normals, &moved, &m.triangles, &ResampleOptions::default())
        });
    }
    let _ = cpu("simplify 50", 3, || attack::apply("simplify", 50.0, &raw, 0).unwrap());
    let _ = cpu("simplify 90", 3, || attack::apply("simplify", 90.0, &raw, 0).unwrap());
}

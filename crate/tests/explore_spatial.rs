mod common;
use common::*;
use meshmark::spatial::{KdTree, TriangleBvh};
use std::time::Instant;

#[test]
#[ignore]
fn explore_spatial() {
    let w = welded("stanford-bunny.obj");
    let t = Instant::now();
    let bvh = TriangleBvh::new(&w.positions, &w.triangles);
    println!("bvh build {:?}", t.elapsed());
    let t = Instant::now();
    let kd = KdTree::new(&w.positions);
    println!("kd build {:?}", t.elapsed());
    let mut rng = TestRng(7);
    let diag = w.bbox_diagonal();
    let pts: Vec<[f64; 3]> = (0..20000)
        .map(|i| {
            let p = w.positions[(i * 7) % w.positions.len()];
            let d = rng.point(-0.01 * diag, 0.01 * diag);
            [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
        })
        .collect();
    let t = Instant::now();
    let mut s = 0.0;
    for &p in &pts {
        s += bvh.closest_point(p).unwrap().distance2;
    }
    println!("closest near {:?} per query {:?}", t.elapsed(), t.elapsed() / 20000);
    let far: Vec<[f64; 3]> = (0..2000).map(|_| rng.point(-0.2, 0.2)).collect();
    let t = Instant::now();
    for &p in &far {
        s += bvh.closest_point(p).unwrap().distance2;
    }
    println!("closest far per query {:?}", t.elapsed() / 2000);
    let t = Instant::now();
    for &p in &pts {
        s += kd.nearest(p).unwrap().1;
    }
    println!("kd per query {:?}", t.elapsed() / 20000);
    let nrm = w.vertex_normals();
    let t = Instant::now();
    let mut hits = 0;
    for (i, &p) in w.positions.iter().enumerate() {
        if bvh.line_nearest(p, nrm[i], 0.02 * diag).is_some() {
            hits += 1;
        }
    }
    println!("line per query {:?} hits {hits}/{}", t.elapsed() / w.positions.len() as u32, w.positions.len());
    println!("{s}");
}

#[test]
#[ignore]
fn explore_kd_small() {
    let mut rng = TestRng(3);
    let w = welded("stanford-bunny.obj");
    let pts: Vec<[f64; 3]> = (0..4096).map(|i| w.positions[(i * 8) % w.positions.len()]).collect();
    let kd = KdTree::new(&pts);
    for spread in [0.001, 0.01, 0.05, 0.2] {
        let q: Vec<[f64; 3]> = (0..50000)
            .map(|i| {
                let p = pts[i % 4096];
                let d = rng.point(-spread, spread);
                [p[0] + d[0], p[1] + d[1], p[2] + d[2]]
            })
            .collect();
        let t = Instant::now();
        let mut s = 0.0;
        for &p in &q {
            s += kd.nearest(p).unwrap().1;
        }
        println!("spread {spread}: {:?} per query ({s})", t.elapsed() / 50000);
    }
}

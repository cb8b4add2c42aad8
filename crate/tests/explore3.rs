mod common;
use common::*;
use meshmark::attack;
use meshmark::mesh::*;
use meshmark::register::{Reference, RegisterOptions};
use meshmark::resample::{resample, ResampleOptions};

#[test]
#[ignore]
fn explore3() {
    let w = welded("cow.obj");
    let raw = as_raw(&w);
    let reference = Reference::new(&w.positions, &w.triangles).unwrap();
    let (m2, _) = attack::similarity::similarity(&raw, 1002);
    let m2 = attack::reorder::reorder(&m2, 2);
    let reg = reference.register_mesh(&m2, &RegisterOptions::default()).unwrap();
    let moved: Vec<[f64; 3]> = m2.positions.iter().map(|&p| reg.transform.apply(p)).collect();
    let nrm = w.vertex_normals();
    let rs = resample(&w.positions, &w.triangles, &nrm, &moved, &m2.triangles, &ResampleOptions::default());
    let adj = w.adjacency();
    for i in 0..w.positions.len() {
        if !rs.found[i] {
            let fs: Vec<f64> = w
                .triangles
                .iter()
                .filter(|t| t.contains(&(i as u32)))
                .map(|t| {
                    let n = cross(
                        sub(w.positions[t[1] as usize], w.positions[t[0] as usize]),
                        sub(w.positions[t[2] as usize], w.positions[t[0] as usize]),
                    );
                    dot(n, nrm[i]) / norm(n)
                })
                .collect();
            println!("erased {i} normal {:?} valence {} face cos {:?}", nrm[i], adj.row(i).len(), fs);
        }
    }
    let d = w.bbox_diagonal();
    let maxerr = (0..w.positions.len())
        .filter(|&i| rs.found[i])
        .map(|i| norm(sub(rs.positions[i], w.positions[i])))
        .fold(0.0, f64::max);
    for i in 0..w.positions.len() {
        let e = norm(sub(rs.positions[i], w.positions[i])) / d;
        if e > 1e-9 {
            let fs: Vec<f64> = w
                .triangles
                .iter()
                .filter(|t| t.contains(&(i as u32)))
                .map(|t| {
                    let n = cross(
                        sub(w.positions[t[1] as usize], w.positions[t[0] as usize]),
                        sub(w.positions[t[2] as usize], w.positions[t[0] as usize]),
                    );
                    dot(n, nrm[i]) / norm(n)
                })
                .collect();
            println!("bad {i} err {e:e} src {:?} off {:e} face cos {:?}", rs.sources[i], rs.normal_offsets[i] / d, fs);
        }
    }
    println!("erasures {} max err rel {:e}", rs.erasures, maxerr / d);
}

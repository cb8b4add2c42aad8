mod common;
use common::*;
use meshmark::attack;
use meshmark::register::{Reference, RegisterOptions};
use meshmark::resample::{resample, ResampleOptions};
use std::time::Instant;

#[test]
#[ignore]
fn explore() {
    for name in ["stanford-bunny.obj", "spot.obj", "fandisk.obj", "cow.obj"] {
        let w = welded(name);
        let raw = as_raw(&w);
        let t = Instant::now();
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        println!("{name}: reference {:?}", t.elapsed());
        for (att, lvl) in [
            ("none", 0.0),
            ("crop", 30.0),
            ("crop", 50.0),
            ("simplify", 90.0),
            ("noise", 0.5),
            ("subdivide-loop", 0.0),
            ("combined", 0.0),
        ] {
            for seed in 0..3u64 {
                let t = Instant::now();
                let m = if att == "none" { raw.clone() } else { attack::apply(att, lvl, &raw, seed).unwrap() };
                let ta = t.elapsed();
                let (m2, sim) = attack::similarity::similarity(&m, 1000 + seed);
                let m2 = attack::reorder::reorder(&m2, seed);
                let t = Instant::now();
                let reg = reference.register_mesh(&m2, &RegisterOptions::default()).unwrap();
                let tr = t.elapsed();
                let truth = if att == "combined" {
                    let c = attack::similarity::random_similarity(attack::derive_seed(seed, 2), 1.0);
                    sim.after(&c).inverse()
                } else {
                    sim.inverse()
                };
                let ang = reg.transform.rotation_angle_to(&truth);
                let se = (reg.transform.scale / truth.scale - 1.0) * 100.0;
                let moved: Vec<[f64; 3]> = m2.positions.iter().map(|&p| reg.transform.apply(p)).collect();
                let t = Instant::now();
                let rs = resample(
                    &w.positions,
                    &w.triangles,
                    &w.vertex_normals(),
                    &moved,
                    &m2.triangles,
                    &ResampleOptions::default(),
                );
                let trs = t.elapsed();
                println!("  {att} {lvl} s{seed}: attack {:?} reg {:?} resample {:?} ang {:.4} scale% {:.4} rms% {:.4} overlap {:.2} erasures {}", ta, tr, trs, ang, se, reg.rms_percent, reg.overlap, rs.erasures);
            }
        }
    }
}

mod common;
use common::*;
use meshmark::attack;
use meshmark::register::{Reference, RegisterOptions};
use std::time::Instant;

#[test]
#[ignore]
fn explore2() {
    let name = std::env::var("MESH").unwrap_or("stanford-bunny.obj".into());
    let att = std::env::var("ATT").unwrap_or("noise".into());
    let lvl: f64 = std::env::var("LVL").unwrap_or("0.5".into()).parse().unwrap();
    let seed: u64 = std::env::var("SEED").unwrap_or("0".into()).parse().unwrap();
    let w = welded(&name);
    let raw = as_raw(&w);
    let t = Instant::now();
    let reference = Reference::new(&w.positions, &w.triangles).unwrap();
    println!("reference {:?}", t.elapsed());
    let m = if att == "none" { raw.clone() } else { attack::apply(&att, lvl, &raw, seed).unwrap() };
    let dir = meshmark::attack::AttackRng::new(seed).unit_vector();
    std::env::set_var("DBG_DIR", format!("{},{},{}", dir[0], dir[1], dir[2]));
    let (m2, sim) = attack::similarity::similarity(&m, 1000 + seed);
    let t = Instant::now();
    let reg = reference.register_mesh(&m2, &RegisterOptions::default()).unwrap();
    for (pc, rc) in [(8usize, 4usize)] {
        let mut o = RegisterOptions::default();
        o.part_candidates = pc;
        o.refine_candidates = rc;
        let r = reference.register_mesh(&m2, &o).unwrap();
        println!(
            "parts {pc} refine {rc}: ang {:.4} rms {:.4}",
            r.transform.rotation_angle_to(&sim.inverse()),
            r.rms_percent
        );
    }
    println!(
        "reg {:?} ang {:.4} scale {:.4} rms {:.4}",
        t.elapsed(),
        reg.transform.rotation_angle_to(&sim.inverse()),
        reg.transform.scale / sim.inverse().scale,
        reg.rms_percent
    );
}

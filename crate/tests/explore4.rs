mod common;
use common::*;
use meshmark::attack;
use meshmark::register::{Reference, RegisterOptions};

#[test]
#[ignore]
fn explore4() {
    for name in ["cow.obj", "spot.obj"] {
        let w = welded(name);
        let raw = as_raw(&w);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        let reg = reference.register_mesh(&raw, &RegisterOptions::default()).unwrap();
        println!("{name} identity: {:?} rms {:e}", reg.transform, reg.rms_percent);
        let (m2, sim) = attack::similarity::similarity(&raw, 1002);
        let reg = reference.register_mesh(&m2, &RegisterOptions::default()).unwrap();
        let e = reg.transform.after(&sim);
        println!("{name} sim: {:?} rms {:e}", e, reg.rms_percent);
    }
}

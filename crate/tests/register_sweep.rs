//! Robustness sweep of registration (ignored by default; about 80 s of CPU): many seeds of every
//! pose-changing attack on every fixture mesh, counting failures (rotation error > 0.5°, or
//! scale error > 0.5 % except under smoothing, which really shrinks the surface). Run with
//! `cargo test --release --test register_sweep -- --ignored --nocapture`; narrow it with
//! `MESHES=cow.obj,teapot.obj ATTS=crop:50,combined:0 SEEDS=10`.

mod common;
use common::*;
use meshmark::attack;
use meshmark::verify::register::{Reference, RegisterOptions};

fn env(k: &str, d: &str) -> String {
    std::env::var(k).unwrap_or(d.into())
}

#[test]
#[ignore = "an 80 s CPU sweep of 832 registrations, run on demand; its hard cases are pinned in tests/register.rs"]
fn registration_sweep() {
    let meshes = env("MESHES", "stanford-bunny.obj,spot.obj,fandisk.obj,cow.obj,teapot.obj");
    let atts = env("ATTS", "crop:10,crop:30,crop:50,combined:0,simplify:90,noise:0.5,smooth:50,quantize:7");
    let seeds: u64 = env("SEEDS", "25").parse().unwrap();
    let opts = RegisterOptions::default();
    let (mut fails, mut total) = (0, 0);
    let t0 = cpu_seconds();
    for name in meshes.split(',') {
        let w = welded(name);
        let raw = as_raw(&w);
        let reference = Reference::new(&w.positions, &w.triangles).unwrap();
        let n = if name.starts_with("stanford") { seeds.min(4) } else { seeds };
        for a in atts.split(',') {
            let (att, level) = a.split_once(':').unwrap();
            let level: f64 = level.parse().unwrap();
            for seed in 100..100 + n {
                let m = attack::apply(att, level, &raw, seed).unwrap();
                let (suspect, sim) = attack::similarity::similarity(&m, seed * 7 + 1);
                let reg = reference.register_mesh(&suspect, &opts).unwrap();
                let truth = if att == "combined" {
                    let inner = attack::similarity::random_similarity(attack::derive_seed(seed, 2), 1.0);
                    sim.after(&inner).inverse()
                } else {
                    sim.inverse()
                };
                let angle = reg.transform.rotation_angle_to(&truth);
                let scale = (reg.transform.scale / truth.scale - 1.0).abs();
                total += 1;
                if angle > 0.5 || (scale > 0.005 && att != "smooth") {
                    fails += 1;
                    println!(
                        "FAIL {name} {att} {level} seed {seed}: angle {angle:.3}°, scale {:.3} %, rms {:.4} %, overlap {:.2}",
                        scale * 100.0,
                        reg.rms_percent,
                        reg.overlap
                    );
                }
            }
        }
    }
    println!("{fails} failures in {total} registrations, {:.1} s CPU", cpu_seconds() - t0);
    assert_eq!(fails, 0);
}

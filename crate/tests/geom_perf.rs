//! Timing of the informed-extraction geometry on the bunny (35,947 vertices, 69,451 faces), in
//! CPU time of this thread: registration + resampling and simplification, each against a bound
//! with headroom over the targets (0.5 s) so a busy machine does not fail it. Run with
//! `--nocapture` to see the numbers.

mod common;
use common::*;
use meshmark::attack;
use meshmark::verify::register::{Reference, RegisterOptions};
use meshmark::verify::resample::{resample, ResampleOptions};

fn timed<T>(reps: usize, mut f: impl FnMut() -> T) -> (T, f64) {
    let t = cpu_seconds();
    let mut out = None;
    for _ in 0..reps {
        out = Some(f());
    }
    (out.unwrap(), (cpu_seconds() - t) / reps as f64)
}

#[test]
fn bunny_timings() {
    let w = welded("stanford-bunny.obj");
    let raw = as_raw(&w);
    let normals = w.vertex_normals();
    for (att, level) in [("noise", 0.5), ("simplify", 50.0), ("crop", 30.0), ("subdivide-loop", 0.0)] {
        let m = attack::apply(att, level, &raw, 1).unwrap();
        let (m, _) = attack::similarity::similarity(&attack::reorder::reorder(&m, 2), 3);
        let ((reg, res), secs) = timed(3, || {
            let reference = Reference::new(&w.positions, &w.triangles).unwrap();
            let reg = reference.register_mesh(&m, &RegisterOptions::default()).unwrap();
            let moved: Vec<[f64; 3]> = m.positions.iter().map(|&p| reg.transform.apply(p)).collect();
            let res = resample(&w.positions, &w.triangles, &normals, &moved, &m.triangles, &ResampleOptions::default())
                .unwrap();
            (reg, res)
        });
        println!(
            "bunny {att} {level}: reference + registration + resampling {:.0} ms CPU (rms {:.4} %, {} erasures)",
            secs * 1000.0,
            reg.rms_percent,
            res.erasures
        );
        assert!(secs < 1.0, "{att}: {secs} s");
    }
    for share in [50.0, 90.0] {
        let (out, secs) = timed(3, || attack::simplify::simplify_share(&raw, share).unwrap());
        println!("bunny simplify {share} %: {:.0} ms CPU ({} faces)", secs * 1000.0, out.triangles.len());
        assert!(secs < 1.0);
    }
}

//! Check of the blind reader's walk back through a smoothing (`schemes::robust::unsmooth`): how
//! far a walk with the reader's fixed-point rounds lands from one solved to convergence, and what
//! a blind read of the unmarked mesh costs, walk included.
//!
//! `cargo run --release --example unsmooth_check -- [--subdivide N] FILE...` (the mesh subdivided
//! at the edge midpoints N times first, for the cost on a big mesh).

mod common;
use common::read_mesh;
use meshmark::attack;
use meshmark::mesh::{bbox_diagonal, WeldedMesh};
use meshmark::pipeline::{extract_mesh, ExtractOptions};
use meshmark::schemes::robust::unsmooth::{border_modes, Unsmoothing, ROUNDS};

/// Steps of the benchmark's smoothing walked back in the rounds check.
const STEPS: usize = 30;

fn main() {
    let mut subdivide = 0;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--subdivide" => subdivide = args.next().and_then(|n| n.parse().ok()).unwrap_or(0),
            path => files.push(path.to_string()),
        }
    }
    for path in files {
        let (name, mut raw) = read_mesh(&path);
        for _ in 0..subdivide {
            raw = attack::apply("subdivide-midpoint", 0.0, &raw, 1).expect("subdivide");
        }
        let smoothed = attack::apply("smooth", STEPS as f64, &raw, 0).expect("smooth");
        let w = WeldedMesh::weld(&smoothed).expect("weld");
        let adjacency = w.adjacency();
        let diagonal = bbox_diagonal(&w.positions);
        let held = &border_modes(&adjacency, &w.triangles)[0];
        let walk = |rounds: usize| {
            let mut back = Unsmoothing::new(&adjacency, held, &w.positions).with_rounds(rounds);
            (0..STEPS - 1).for_each(|_| {
                back.step_back();
            });
            back.step_back().to_vec()
        };
        let solved = walk(30);
        let gaps: Vec<String> = [ROUNDS - 1, ROUNDS, ROUNDS + 1]
            .iter()
            .map(|&r| {
                let x = walk(r);
                let gap = x
                    .iter()
                    .zip(&solved)
                    .map(|(a, b)| meshmark::numeric::vec3::dist2(*a, *b).sqrt())
                    .fold(0.0, f64::max);
                format!("{r} rounds {:.1e}", gap / diagonal)
            })
            .collect();
        let opts = ExtractOptions { key: "unsmooth-check".into(), ..Default::default() };
        let start = std::time::Instant::now();
        let read = extract_mesh(&raw, None, &opts).expect("read");
        println!(
            "{name} ({} vertices): walked back {STEPS} steps, largest gap to 30 rounds in diagonals: {}; \
             blind read of the unmarked mesh {:.2} s (detected {})",
            w.positions.len(),
            gaps.join(", "),
            start.elapsed().as_secs_f64(),
            read.detected
        );
    }
}

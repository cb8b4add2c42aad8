//! `npm run bench:tracing`: traces leaks through a list of recipients. For each mesh, copies are
//! marked for k buyers drawn from a list of 1,000 (k = 1 to 5), combined (mean, median, region,
//! vertex), attacked (none, noise 0.1 %, simplification 50 %), read informed and (where the
//! connectivity is kept) blind, and the whole list traced: colluders named, innocents accused,
//! the smallest colluder bound, seconds for the trace. `--calibrate` instead runs innocent
//! lists, wrong keys and unmarked meshes and prints the observed false-accusation rate and the
//! share of innocent bounds at or below 10⁻¹, 10⁻², 10⁻³ beside those levels.
//!
//!   tracing [--trials N] [--recipients N] [--calibrate] FILE...

use meshmark::attack::{self, collude::collude, collude::Combine};
use meshmark::mesh::RawMesh;
use meshmark::pipeline::{
    extract_prepared, prepare_original, trace, EmbedOptions, ExtractOptions, Prepared, Recipient,
};
use meshmark::schemes::key::Key;
use meshmark::schemes::payload::payload_hex;
use meshmark::schemes::trace::recipient_payload;
use meshmark::spectral::Model;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::time::Instant;

const KEY: &str = "shop passphrase";

struct Mesh {
    name: String,
    raw: RawMesh,
    prepared: Prepared,
    original: Model,
}

/// Sums over the trials of one cell of the table.
#[derive(Default)]
struct Cell {
    trials: usize,
    colluders: usize,
    named_colluders: usize,
    innocents_named: usize,
    min_lp: f64,
    seconds: f64,
    reads_failed: usize,
}

fn main() {
    let mut trials = 2usize;
    let mut n_rec = 1000usize;
    let mut calibrate = false;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--trials" => trials = args.next().and_then(|t| t.parse().ok()).unwrap_or(trials),
            "--recipients" => n_rec = args.next().and_then(|t| t.parse().ok()).unwrap_or(n_rec),
            "--calibrate" => calibrate = true,
            _ => files.push(a),
        }
    }
    let ids: Vec<String> = (0..n_rec).map(|i| format!("buyer{i:04}")).collect();
    let list: Vec<Recipient> = ids.iter().map(|id| Recipient { id: id.clone(), message: None }).collect();
    let mut rng = ChaCha20Rng::seed_from_u64(0x7ace);
    for path in &files {
        let mut mesh = load(path);
        if calibrate {
            calibration(&mut mesh, &list, &mut rng);
        } else {
            table(&mut mesh, &ids, &list, trials, &mut rng);
        }
    }
}

fn load(path: &str) -> Mesh {
    let name = std::path::Path::new(path).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let prepared = Prepared::from_file(&name, &bytes, &[], None).unwrap_or_else(|e| panic!("{path}: {e}"));
    let raw = prepared.raw().expect("prepared from a file").clone();
    let original = prepare_original(&raw, None).unwrap_or_else(|e| panic!("{path}: {e}"));
    Mesh { name, raw, prepared, original }
}

/// The copy marked for `id`.
fn copy_for(mesh: &mut Mesh, id: &str) -> RawMesh {
    let message = format!("hex:{}", payload_hex(recipient_payload(&Key::from_passphrase(KEY), id)));
    let opts = EmbedOptions { key: KEY.into(), message, ..Default::default() };
    let (positions, _) = mesh.prepared.embed_positions(&opts, &mut |_, _, _| {}).expect("embed");
    RawMesh { positions, triangles: mesh.raw.triangles.clone() }
}

fn attacked(m: &RawMesh, attack: &str, seed: u64) -> RawMesh {
    match attack {
        "none" => m.clone(),
        "noise0.1" => attack::apply("noise", 0.1, m, seed).expect("noise"),
        "simplify50" => attack::apply("simplify", 50.0, m, seed).expect("simplify"),
        other => panic!("unknown attack {other}"),
    }
}

fn read(mesh: &Mesh, suspect: &RawMesh, informed: bool, key: &str) -> Option<meshmark::pipeline::ExtractReport> {
    let opts = ExtractOptions { key: key.into(), ..Default::default() };
    extract_prepared(suspect, informed.then_some(&mesh.original), &opts).ok()
}

fn table(mesh: &mut Mesh, ids: &[String], list: &[Recipient], trials: usize, rng: &mut ChaCha20Rng) {
    println!(
        "{} ({} vertices), {} recipients, {} trials a row",
        mesh.name,
        mesh.original.mesh.vertex_count(),
        list.len(),
        trials
    );
    println!(
        "{:>2} {:<7} {:<11} {:<8} {:>15} {:>9} {:>13} {:>8}",
        "k", "combine", "attack", "read", "colluders named", "innocents", "min log10 p", "seconds"
    );
    for k in 1..=5usize {
        for combine in ["mean", "median", "region", "vertex"] {
            // One copy has nothing to combine; the median of two is their mean.
            if (k == 1 && combine != "mean") || (k == 2 && combine == "median") {
                continue;
            }
            for attack in ["none", "noise0.1", "simplify50"] {
                let mut cells =
                    [Cell { min_lp: 0.0, ..Default::default() }, Cell { min_lp: 0.0, ..Default::default() }];
                for _ in 0..trials {
                    let mut colluders: Vec<usize> = Vec::new();
                    while colluders.len() < k {
                        let c = (rng.next_u64() % ids.len() as u64) as usize;
                        if !colluders.contains(&c) {
                            colluders.push(c);
                        }
                    }
                    let copies: Vec<RawMesh> = colluders.iter().map(|&c| copy_for(mesh, &ids[c])).collect();
                    let refs: Vec<&RawMesh> = copies.iter().collect();
                    let combined = collude(&refs, Combine::from_name(combine).unwrap(), rng.next_u64()).unwrap();
                    let suspect = attacked(&combined, attack, rng.next_u64());
                    for (ci, informed) in [(0, true), (1, false)] {
                        if !informed && attack == "simplify50" {
                            continue;
                        }
                        let cell = &mut cells[ci];
                        cell.trials += 1;
                        cell.colluders += k;
                        let Some(report) = read(mesh, &suspect, informed, KEY) else {
                            cell.reads_failed += 1;
                            continue;
                        };
                        let started = Instant::now();
                        let t = trace(&report, KEY, list, None).expect("trace");
                        cell.seconds += started.elapsed().as_secs_f64();
                        for r in &t.results {
                            let colluder = colluders.iter().any(|&c| ids[c] == r.id);
                            if colluder {
                                cell.min_lp = cell.min_lp.min(r.log10_p_value);
                                cell.named_colluders += r.named as usize;
                            } else {
                                cell.innocents_named += r.named as usize;
                            }
                        }
                    }
                }
                for (cell, how) in cells.iter().zip(["informed", "blind"]) {
                    if cell.trials == 0 {
                        continue;
                    }
                    println!(
                        "{:>2} {:<7} {:<11} {:<8} {:>9} of {:<3} {:>9} {:>13.1} {:>8.3}{}",
                        k,
                        combine,
                        attack,
                        how,
                        cell.named_colluders,
                        cell.colluders,
                        cell.innocents_named,
                        cell.min_lp,
                        cell.seconds / cell.trials as f64,
                        if cell.reads_failed > 0 {
                            format!("  ({} reads failed)", cell.reads_failed)
                        } else {
                            String::new()
                        }
                    );
                }
            }
        }
    }
}

/// Innocent-only traces: unmarked meshes, marked copies traced under a wrong key, and marked
/// copies (one to three colluders, mean) traced against a list that does not hold them.
fn calibration(mesh: &mut Mesh, list: &[Recipient], rng: &mut ChaCha20Rng) {
    let levels = [1e-1, 1e-2, 1e-3];
    let mut tests = 0usize;
    let mut named = 0usize;
    let mut below = [0usize; 3];
    let mut record = |t: &meshmark::pipeline::TraceReport| {
        for r in &t.results {
            tests += 1;
            named += r.named as usize;
            for (b, l) in below.iter_mut().zip(levels) {
                *b += (r.p_value <= l) as usize;
            }
        }
    };
    let outsiders: Vec<String> = (0..5).map(|i| format!("outsider{i}")).collect();
    for round in 0..4 {
        // Unmarked, as it is and lightly attacked.
        let plain = if round == 0 { mesh.raw.clone() } else { attacked(&mesh.raw, "noise0.1", rng.next_u64()) };
        for informed in [true, false] {
            if let Some(r) = read(mesh, &plain, informed, KEY) {
                record(&trace(&r, KEY, list, None).unwrap());
            }
        }
        // Marked for outsiders (not on the list), one to three of them averaged.
        let k = 1 + round % 3;
        let copies: Vec<RawMesh> = outsiders[..k].iter().map(|id| copy_for(mesh, id)).collect();
        let refs: Vec<&RawMesh> = copies.iter().collect();
        let leaked = collude(&refs, Combine::Mean, rng.next_u64()).unwrap();
        for informed in [true, false] {
            if let Some(r) = read(mesh, &leaked, informed, KEY) {
                record(&trace(&r, KEY, list, None).unwrap());
            }
            // The same file read and traced under a wrong key.
            let wrong = format!("wrong key {}", rng.next_u64());
            if let Some(r) = read(mesh, &leaked, informed, &wrong) {
                record(&trace(&r, &wrong, list, None).unwrap());
            }
        }
    }
    println!(
        "{}: {} innocent candidate tests, {} named (bound per list 1e-6); share with p <= 0.1: {:.4}, <= 0.01: {:.5}, <= 0.001: {:.6}",
        mesh.name,
        tests,
        named,
        below[0] as f64 / tests as f64,
        below[1] as f64 / tests as f64,
        below[2] as f64 / tests as f64
    );
}

//! False-positive measurement: reads unmarked meshes (as they are and after harmless edits) and
//! marked meshes under random wrong keys, blind and informed, and counts how often a verdict says
//! `detected` and how often `pValue` falls below each threshold — a calibrated p-value is at
//! or below t in at most a share t of the trials. The key-independent work (decomposition,
//! registration, resampling) is done once per suspect, the reads once per key, exactly as
//! `extract` does them.

use meshmark::attack;
use meshmark::mesh::RawMesh;
use meshmark::pipeline::{embed_mesh, prepare_original, prepare_suspect, read_prepared, EmbedOptions, ExtractOptions};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;

const THRESHOLDS: [f64; 5] = [0.5, 0.1, 0.01, 1e-3, 1e-6];

struct Row {
    mesh: String,
    scheme: String,
    suspect: String,
    evidence: &'static str,
    p: Vec<f64>,
    detected: usize,
}

fn main() {
    let mut keys = 40usize;
    let mut schemes = vec!["robust".to_string(), "classic".to_string()];
    let mut classic_keys = 10usize;
    let mut json = false;
    let mut files = Vec::new();
    let mut args = std::env::args();
    args.next(); // the program itself
    while let Some(a) = args.next() {
        match a.as_str() {
            "--keys" => keys = args.next().and_then(|t| t.parse().ok()).unwrap_or(keys),
            "--classic-keys" => classic_keys = args.next().and_then(|t| t.parse().ok()).unwrap_or(classic_keys),
            "--schemes" => schemes = args.next().unwrap_or_default().split(',').map(String::from).collect(),
            "--json" => json = true,
            _ => files.push(a),
        }
    }
    let mut rng = ChaCha20Rng::seed_from_u64(0xfa15e);
    let mut rows: Vec<Row> = Vec::new();
    for path in &files {
        let name = std::path::Path::new(path).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let raw = meshmark::io::read(&name, &bytes).unwrap_or_else(|e| panic!("{path}: {e}")).mesh().clone();
        for scheme in &schemes {
            let n_keys = if scheme == "classic" { classic_keys } else { keys };
            let original = prepare_original(&raw, Some(scheme)).unwrap_or_else(|e| panic!("{name}: {e}"));
            let owner = EmbedOptions {
                key: format!("owner-{:x}", rng.next_u64()),
                message: format!("hex:{:016x}", rng.next_u64()),
                strength: None,
                scheme: Some(scheme.clone()),
            };
            let marked = match embed_mesh(&raw, &owner) {
                Ok((positions, _)) => RawMesh { positions, triangles: raw.triangles.clone() },
                Err(e) => {
                    eprintln!("{name} {scheme}: cannot mark ({e}); unmarked suspects only");
                    raw.clone()
                }
            };
            // A smoothed copy is followed along what the original predicts before it is read
            // (`follow_shape`), and walked back step by step when read alone (`unsmooth`): a
            // marked one read under wrong keys checks that neither, made without a key, adds
            // anything a key could find.
            let smoothed_marked =
                (scheme == "robust").then(|| attack::apply("smooth", 30.0, &marked, 0).expect("attack"));
            // A simplified copy keeps most of its vertices where they were, which the radial
            // layer reads blind: a marked one under wrong keys checks that it finds nothing there.
            let simplified_marked =
                (scheme == "robust").then(|| attack::apply("simplify", 10.0, &marked, 0).expect("attack"));
            let mut suspects: Vec<(String, RawMesh)> =
                vec![("unmarked".into(), raw.clone()), ("marked, wrong key".into(), marked)];
            if scheme == "robust" {
                for (attack, level) in [("noise", 0.1), ("simplify", 50.0), ("crop", 30.0), ("smooth", 30.0)] {
                    let m = attack::apply(attack, level, &raw, rng.next_u64()).expect("attack");
                    suspects.push((format!("unmarked, {attack} {level}"), m));
                }
            }
            if let Some(m) = smoothed_marked {
                suspects.push(("marked, smooth 30, wrong key".into(), m));
            }
            if let Some(m) = simplified_marked {
                suspects.push(("marked, simplify 10, wrong key".into(), m));
            }
            for (label, suspect) in &suspects {
                for informed in [false, true] {
                    let against = informed.then_some(&original);
                    let prepared = match prepare_suspect(suspect, against, Some(scheme)) {
                        Ok(p) => p,
                        Err(e) => {
                            eprintln!("{name} {scheme} {label}: {e}");
                            continue;
                        }
                    };
                    let mut row = Row {
                        mesh: name.clone(),
                        scheme: scheme.clone(),
                        suspect: label.clone(),
                        evidence: if informed { "informed" } else { "blind" },
                        p: Vec::new(),
                        detected: 0,
                    };
                    for _ in 0..n_keys {
                        let opts = ExtractOptions {
                            key: format!("random-{:x}", rng.next_u64()),
                            original: None,
                            message: None,
                            scheme: Some(scheme.clone()),
                        };
                        let r = read_prepared(&prepared, against, &opts).expect("read");
                        row.p.push(r.p_value);
                        row.detected += r.detected as usize;
                    }
                    rows.push(row);
                }
            }
        }
    }
    report(&rows, json);
}

fn share_below(p: &[f64], t: f64) -> f64 {
    p.iter().filter(|&&x| x <= t).count() as f64 / p.len().max(1) as f64
}

fn report(rows: &[Row], json: bool) {
    if json {
        for r in rows {
            let min = r.p.iter().cloned().fold(1.0, f64::min);
            println!(
                "{{\"mesh\":\"{}\",\"scheme\":\"{}\",\"suspect\":\"{}\",\"evidence\":\"{}\",\"trials\":{},\"detected\":{},\"minPValue\":{:e}}}",
                r.mesh, r.scheme, r.suspect, r.evidence, r.p.len(), r.detected, min
            );
        }
    } else {
        println!(
            "{:<20} {:<8} {:<26} {:<9} {:>7} {:>9} {:>10}",
            "mesh", "scheme", "suspect", "evidence", "trials", "detected", "min p"
        );
        for r in rows {
            let min = r.p.iter().cloned().fold(1.0, f64::min);
            println!(
                "{:<20} {:<8} {:<26} {:<9} {:>7} {:>9} {:>10.2e}",
                r.mesh,
                r.scheme,
                r.suspect,
                r.evidence,
                r.p.len(),
                r.detected,
                min
            );
        }
    }
    for scheme in ["robust", "classic"] {
        let all: Vec<f64> = rows.iter().filter(|r| r.scheme == scheme).flat_map(|r| r.p.iter().copied()).collect();
        if all.is_empty() {
            continue;
        }
        let detected: usize = rows.iter().filter(|r| r.scheme == scheme).map(|r| r.detected).sum();
        let n = all.len() as f64;
        if json {
            let cal: Vec<String> = THRESHOLDS
                .iter()
                .map(|&t| format!("{{\"threshold\":{t:e},\"observed\":{:e}}}", share_below(&all, t)))
                .collect();
            println!(
                "{{\"scheme\":\"{scheme}\",\"trials\":{},\"detected\":{detected},\"calibration\":[{}]}}",
                all.len(),
                cal.join(",")
            );
            continue;
        }
        println!();
        println!("{scheme}: {} trials (unmarked meshes and wrong keys), {detected} detected", all.len());
        println!("  {:>10} {:>10} {:>12}  calibrated (observed ≤ t + 3σ)", "p ≤ t", "observed", "expected ≤");
        for t in THRESHOLDS {
            let observed = share_below(&all, t);
            let slack = 3.0 * (t * (1.0 - t) / n).sqrt();
            let ok = observed <= t + slack;
            println!("  {:>10.0e} {:>10.4} {:>12.4}  {}", t, observed, t, if ok { "yes" } else { "NO" });
        }
    }
}

//! `npm run bench:scenes`: a marked model inside bigger files, read blind and against the
//! original. Scenes are OBJ files with one object per model (beside another model, beside one
//! 3 times its size, as a tenth of the scene's vertices, among four others) or with every model
//! joined into one object (kit-bashed: turned and moved beside one 3 times its size, inside a
//! scene 10 times its size), each untouched,
//! under one similarity of the whole scene, noise 0.1 % of the whole scene and simplification
//! 50 % of every object; then the same scenes without the mark under many keys, for false finds.
//!
//! Usage: scenes [--trials N] [--false-keys K] MODEL OTHER... (mesh files; MODEL is marked)

use meshmark::attack;
use meshmark::mesh::{bbox_diagonal, RawMesh};
use meshmark::pipeline::{embed_mesh, extract_file, EmbedOptions, ExtractOptions};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::time::Instant;

/// One object of a scene: its name and mesh, already placed.
type Object = (String, RawMesh);

fn load(path: &str) -> RawMesh {
    let name = std::path::Path::new(path).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    meshmark::io::read(&name, &bytes).unwrap_or_else(|e| panic!("{path}: {e}")).mesh().clone()
}

fn stem(path: &str) -> String {
    std::path::Path::new(path).file_stem().map(|n| n.to_string_lossy().to_string()).unwrap_or_default()
}

/// `mesh` scaled to a bounding-box diagonal of `diagonal` and moved so its box starts at `at`.
fn place(mesh: &RawMesh, diagonal: f64, at: [f64; 3]) -> RawMesh {
    let d = bbox_diagonal(&mesh.positions).max(1e-300);
    let mut lo = [f64::INFINITY; 3];
    for p in &mesh.positions {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
        }
    }
    let s = diagonal / d;
    RawMesh {
        positions: mesh.positions.iter().map(|p| [0, 1, 2].map(|k| (p[k] - lo[k]) * s + at[k])).collect(),
        triangles: mesh.triangles.clone(),
    }
}

/// The scene as one OBJ file, an `o` line per object.
fn obj_text(objects: &[Object]) -> Vec<u8> {
    let named: Vec<(&str, &RawMesh)> = objects.iter().map(|(n, m)| (n.as_str(), m)).collect();
    meshmark::io::fresh::obj_objects(&named)
}

/// The objects as one mesh, in order.
fn joined(objects: &[Object]) -> RawMesh {
    let mut all = RawMesh::default();
    for (_, m) in objects {
        let base = all.positions.len() as u32;
        all.positions.extend(&m.positions);
        all.triangles.extend(m.triangles.iter().map(|t| t.map(|i| i + base)));
    }
    all
}

/// The scene as an OBJ file: an object per model, or every model in one object (`join`).
fn scene_text(objects: &[Object], join: bool) -> Vec<u8> {
    if join {
        obj_text(&[("scene".to_string(), joined(objects))])
    } else {
        obj_text(objects)
    }
}

/// `mesh` turned by `angle` about the vertical (y) axis, about the origin.
fn turned(mesh: &RawMesh, angle: f64) -> RawMesh {
    let (c, s) = (angle.cos(), angle.sin());
    RawMesh {
        positions: mesh.positions.iter().map(|p| [c * p[0] + s * p[2], p[1], -s * p[0] + c * p[2]]).collect(),
        triangles: mesh.triangles.clone(),
    }
}

/// Applies `attack` to the scene: attacks that only move vertices run on the whole scene at once
/// (so "noise 0.1 %" is of the whole scene's size), simplification on every object.
fn attacked(objects: &[Object], name: &str, level: f64, seed: u64) -> Vec<Object> {
    if name == "none" {
        return objects.to_vec();
    }
    if !attack::moves_vertices_only(name) {
        return objects
            .iter()
            .map(|(n, m)| (n.clone(), attack::apply(name, level, m, seed).unwrap_or_else(|_| m.clone())))
            .collect();
    }
    let moved = attack::apply(name, level, &joined(objects), seed).expect("a vertex attack on a valid scene");
    let mut out = Vec::new();
    let mut at = 0usize;
    for (n, m) in objects {
        let positions = moved.positions[at..at + m.positions.len()].to_vec();
        out.push((n.clone(), RawMesh { positions, triangles: m.triangles.clone() }));
        at += m.positions.len();
    }
    out
}

/// The scenes around `model` (already placed at the origin with its own diagonal), with the
/// other meshes: (scene name, objects, whether they are joined into one object).
fn scenes(model: &Object, others: &[Object]) -> Vec<(String, Vec<Object>, bool)> {
    let d = bbox_diagonal(&model.1.positions);
    let other = |i: usize, size: f64, x: f64| -> Object {
        let (n, m) = &others[i % others.len()];
        (format!("{n}-{i}"), place(m, size * d, [x * d, 0.0, 0.0]))
    };
    let mut out = vec![
        ("beside another".to_string(), vec![other(0, 1.0, 1.5), model.clone()], false),
        ("beside one 3x its size".to_string(), vec![other(1, 3.0, 1.5), model.clone()], false),
    ];
    // A tenth of the scene's vertices: others of the model's size until they hold nine times
    // its vertices.
    let mut tenth = vec![model.clone()];
    let (mut held, mut i) = (0usize, 0usize);
    while held < 9 * model.1.positions.len() {
        let o = other(i, 1.0, 1.5 * (i + 1) as f64);
        held += o.1.positions.len();
        tenth.push(o);
        i += 1;
    }
    out.push(("a tenth of the vertices".to_string(), tenth, false));
    let mut five = vec![other(0, 1.0, 1.5), other(1, 0.5, 3.0), model.clone(), other(2, 2.0, 4.5), other(3, 1.0, 7.5)];
    five.rotate_left(1);
    out.push(("five objects".to_string(), five, false));
    // Kit-bashed: the model turned and moved, joined to the others in one object, so the file
    // names no part of it.
    let moved = |m: &Object| -> Object {
        let t = turned(&m.1, 0.9);
        (
            m.0.clone(),
            RawMesh { positions: t.positions.iter().map(|p| [p[0], p[1] + 0.3 * d, p[2] - 2.0 * d]).collect(), ..t },
        )
    };
    out.push(("one object, beside 3x".to_string(), vec![other(1, 3.0, 1.5), moved(model)], true));
    // Inside a scene 10 times its size: others around it until they span ten diagonals.
    let mut big = vec![moved(model)];
    for (i, (size, x)) in [(3.0, 1.5), (2.0, 5.0), (4.0, -6.0), (1.0, 7.5)].into_iter().enumerate() {
        big.push(other(i, size, x));
    }
    out.push(("one object, 10x scene".to_string(), big, true));
    out
}

const ATTACKS: &[(&str, &str, f64)] = &[
    ("untouched", "none", 0.0),
    ("similarity", "similarity", 0.0),
    ("noise 0.1 %", "noise", 0.1),
    ("simplify 50 %", "simplify", 50.0),
];

fn main() {
    let mut trials = 1usize;
    let mut false_keys = 16usize;
    let mut files = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--trials" => trials = args.next().and_then(|t| t.parse().ok()).unwrap_or(1),
            "--false-keys" => false_keys = args.next().and_then(|t| t.parse().ok()).unwrap_or(16),
            _ => files.push(a),
        }
    }
    if files.len() < 2 {
        eprintln!("usage: scenes [--trials N] [--false-keys K] MODEL OTHER...");
        std::process::exit(2);
    }
    let model_raw = load(&files[0]);
    let others: Vec<Object> = files[1..].iter().map(|f| (stem(f), load(f))).collect();
    let d = bbox_diagonal(&model_raw.positions);
    let model_placed = place(&model_raw, d, [0.0; 3]);
    let original = obj_text(&[("original".to_string(), model_placed.clone())]);
    let mut rng = ChaCha20Rng::seed_from_u64(20261223);
    println!(
        "{} ({} vertices) in scenes with {}",
        stem(&files[0]),
        model_raw.positions.len(),
        files[1..].iter().map(|f| stem(f)).collect::<Vec<_>>().join(", ")
    );
    println!(
        "{:<26} {:<14} {:>8} {:>10} {:>8} {:>10} {:>10} {:>8}",
        "scene", "attack", "vertices", "blind", "errors", "informed", "errors", "sec"
    );
    let mut false_reads = 0usize;
    let mut false_finds = 0usize;
    for trial in 0..trials {
        let key = format!("scenes-{trial}-{:x}", rng.next_u64());
        let message = format!("hex:{:016x}", rng.next_u64());
        let (positions, _) = embed_mesh(
            &model_placed,
            &EmbedOptions { key: key.clone(), message: message.clone(), ..Default::default() },
        )
        .expect("the model takes a mark");
        let marked: Object = ("marked".to_string(), RawMesh { positions, triangles: model_placed.triangles.clone() });
        let clean: Object = ("unmarked".to_string(), model_placed.clone());
        for ((scene, objects, join), (_, clean_objects, _)) in
            scenes(&marked, &others).into_iter().zip(scenes(&clean, &others))
        {
            for &(label, name, level) in ATTACKS {
                let seed = rng.next_u64();
                let suspect = scene_text(&attacked(&objects, name, level, seed), join);
                let vertices: usize = objects.iter().map(|o| o.1.positions.len()).sum();
                let blind = ExtractOptions { key: key.clone(), message: Some(message.clone()), ..Default::default() };
                let informed =
                    ExtractOptions { original: Some(("original.obj".into(), original.clone())), ..blind.clone() };
                let t = Instant::now();
                let b = extract_file("scene.obj", &suspect, &blind);
                let i = extract_file("scene.obj", &suspect, &informed);
                let secs = t.elapsed().as_secs_f64();
                let cell = |r: &meshmark::error::Result<meshmark::pipeline::ExtractReport>| match r {
                    Ok(r) => (
                        if r.message_found == Some(true) { "found" } else { "-" },
                        r.bit_errors.map_or("-".to_string(), |e| e.to_string()),
                    ),
                    Err(_) => ("error", "-".to_string()),
                };
                let (bf, be) = cell(&b);
                let (inf, ie) = cell(&i);
                println!("{scene:<26} {label:<14} {vertices:>8} {bf:>10} {be:>8} {inf:>10} {ie:>8} {secs:>8.2}");
                // The same scene without the mark, under this key and others: nothing may be found.
                let clean_suspect = scene_text(&attacked(&clean_objects, name, level, seed), join);
                let keys = if trial == 0 { false_keys } else { 1 };
                for k in 0..keys {
                    let key = if k == 0 { key.clone() } else { format!("other-{k}-{:x}", rng.next_u64()) };
                    let opts = ExtractOptions { key, message: Some(message.clone()), ..Default::default() };
                    for o in [opts.clone(), ExtractOptions { original: informed.original.clone(), ..opts }] {
                        if let Ok(r) = extract_file("clean.obj", &clean_suspect, &o) {
                            false_reads += 1;
                            false_finds += r.detected as usize;
                        }
                    }
                }
            }
        }
    }
    println!("\nfalse finds: {false_finds} in {false_reads} reads of the scenes without the mark (blind and informed)");
}

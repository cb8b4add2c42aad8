//! Check of the blind read through the radial layer (`schemes::robust::radial`): marks each file
//! under two keys, puts the marked copy through renumbering, fine rounding, simplifications and
//! light noise and smoothing, and prints each blind read's bit errors (\* where the message was
//! found), whether it was detected and its p-value.
//!
//! `cargo run --release --example radial_check -- FILE...`

mod common;
use common::read_mesh;
use meshmark::attack;
use meshmark::pipeline::{embed_mesh, extract_mesh, EmbedOptions, ExtractOptions};

fn main() {
    let files: Vec<String> = std::env::args().skip(1).collect();
    let message = "hex:0123456789abcdef";
    for path in files {
        let (name, raw) = read_mesh(&path);
        for (t, key) in ["k1", "k2"].iter().enumerate() {
            let opts = EmbedOptions { key: key.to_string(), message: message.into(), ..Default::default() };
            let (positions, _) = embed_mesh(&raw, &opts).expect("embed");
            let marked = meshmark::mesh::RawMesh { positions, triangles: raw.triangles.clone() };
            let mut cells = Vec::new();
            for (attack, level) in [
                ("reorder", 0.0),
                ("quantize", 16.0),
                ("quantize", 12.0),
                ("simplify", 1.5),
                ("simplify", 10.0),
                ("simplify", 30.0),
                ("noise", 0.05),
                ("smooth", 5.0),
            ] {
                let copy = attack::apply(attack, level, &marked, t as u64 + 1).expect("attack");
                let ex = ExtractOptions { key: key.to_string(), message: Some(message.into()), ..Default::default() };
                let r = extract_mesh(&copy, None, &ex).expect("read");
                cells.push(format!(
                    "{attack} {level}: {} bits{}{} p {:.0e}",
                    r.bit_errors.unwrap_or(64),
                    if r.message_found == Some(true) { "*" } else { "" },
                    if r.detected { " det" } else { "" },
                    r.p_value
                ));
            }
            println!("{name} key {key}: {}", cells.join(" | "));
        }
    }
}

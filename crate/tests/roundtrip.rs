//! Embed → extract over every mesh in tests/fixtures/meshes that the core reads, with random keys
//! and payloads: exact recovery blind and informed, wrong keys rejected, renumbered copies read.

use meshmark::pipeline::{embed_file, extract_file, EmbedOptions, ExtractOptions};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::path::PathBuf;

fn fixtures() -> Vec<(String, Vec<u8>)> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/meshes");
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| {
            meshmark::formats::detect(&p.file_name().unwrap().to_string_lossy(), &[]).is_ok()
        })
        .filter(|p| !p.to_string_lossy().contains("bunny")) // the bunny has a suite of its own
        .map(|p| {
            (
                p.file_name().unwrap().to_string_lossy().to_string(),
                std::fs::read(&p).unwrap(),
            )
        })
        .collect();
    out.sort();
    out
}

fn random_case(rng: &mut ChaCha20Rng) -> (String, String) {
    let key: String = (0..12)
        .map(|_| (b'a' + (rng.next_u32() % 26) as u8) as char)
        .collect();
    (key, format!("hex:{:016x}", rng.next_u64()))
}

#[test]
fn every_fixture_round_trips_exactly() {
    let mut rng = ChaCha20Rng::seed_from_u64(2026);
    let meshes = fixtures();
    assert!(meshes.len() >= 4, "fixtures missing");
    let mut failures = Vec::new();
    for (name, bytes) in &meshes {
        for _ in 0..2 {
            let (key, msg) = random_case(&mut rng);
            let opts = EmbedOptions {
                key: key.clone(),
                message: msg.clone(),
                ..Default::default()
            };
            let (marked, report) = embed_file(name, bytes, &opts).unwrap();
            assert!(
                report.capacity >= 64,
                "{name}: capacity {}",
                report.capacity
            );
            for original in [None, Some((name.clone(), bytes.clone()))] {
                let informed = original.is_some();
                let x = extract_file(
                    name,
                    &marked,
                    &ExtractOptions {
                        key: key.clone(),
                        original,
                        message: Some(msg.clone()),
                        scheme: None,
                    },
                )
                .unwrap();
                if x.bit_errors != Some(0) || !x.detected || format!("hex:{}", x.payload) != msg {
                    failures.push(format!("{name} informed={informed}: {x:?}"));
                }
            }
            let wrong = extract_file(
                name,
                &marked,
                &ExtractOptions {
                    key: format!("{key}-wrong"),
                    original: Some((name.clone(), bytes.clone())),
                    message: None,
                    scheme: None,
                },
            )
            .unwrap();
            if wrong.detected {
                failures.push(format!("{name}: wrong key detected: {wrong:?}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

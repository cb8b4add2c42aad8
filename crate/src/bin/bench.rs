//! Native benchmark: embed and extract each file given on the command line several times and
//! print one JSON line per file (median seconds), for `npm run bench` to show beside Node wasm;
//! with `--profile`, the time of each phase of one embed, blind and informed read instead.

use meshmark::pipeline::{embed_file, extract_file, EmbedOptions, ExtractOptions};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A short digest of the marked file, so runs of two builds can be checked for the same bytes.
fn fnv1a(bytes: &[u8]) -> String {
    let h = bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3));
    format!("{h:016x}")
}

fn main() {
    let mut runs = 3usize;
    let mut scheme: Option<String> = None;
    let mut strength: Option<f64> = None;
    let mut files = Vec::new();
    let mut profile = false;
    let mut args = std::env::args();
    args.next(); // the program itself
    while let Some(a) = args.next() {
        match a.as_str() {
            "--runs" => runs = args.next().and_then(|r| r.parse().ok()).unwrap_or(3),
            "--scheme" => scheme = args.next(),
            "--strength" => strength = args.next().and_then(|s| s.parse().ok()),
            "--profile" => profile = true,
            _ => files.push(a),
        }
    }
    for path in files {
        let name = std::path::Path::new(&path).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let bytes = match std::fs::read(&path) {
            Ok(b) => b,
            Err(e) => {
                eprintln!("bench: {path}: {e}");
                std::process::exit(1);
            }
        };
        if profile {
            let started = Instant::now();
            let mut clock = || started.elapsed().as_secs_f64();
            match meshmark::pipeline::profile::profile(&name, &bytes, &mut clock) {
                Ok(phases) => println!(
                    "{{\"file\":\"{name}\",\"profile\":{}}}",
                    serde_json::to_string(&phases).expect("phases serialize")
                ),
                Err(e) => {
                    eprintln!("bench: {path}: {e}");
                    std::process::exit(1);
                }
            }
            continue;
        }
        let opts = EmbedOptions {
            key: "bench-key".into(),
            message: "hex:0123456789abcdef".into(),
            strength,
            scheme: scheme.clone(),
        };
        let mut embed_s = Vec::new();
        let mut extract_s = Vec::new();
        let mut informed_s = Vec::new();
        let mut report = None;
        let mut digest = String::new();
        let mut ok = true;
        for _ in 0..runs {
            let t = Instant::now();
            let (out, r) = match embed_file(&name, &bytes, &opts) {
                Ok(x) => x,
                Err(e) => {
                    eprintln!("bench: {path}: {e}");
                    std::process::exit(1);
                }
            };
            embed_s.push(t.elapsed().as_secs_f64());
            digest = fnv1a(&out);
            let xo = ExtractOptions {
                key: "bench-key".into(),
                original: None,
                message: Some(opts.message.clone()),
                scheme: scheme.clone(),
            };
            let t = Instant::now();
            let x = extract_file(&name, &out, &xo).expect("extract");
            extract_s.push(t.elapsed().as_secs_f64());
            ok &= x.bit_errors == Some(0);
            let xo = ExtractOptions { original: Some((name.clone(), bytes.clone())), ..xo };
            let t = Instant::now();
            let x = extract_file(&name, &out, &xo).expect("extract");
            informed_s.push(t.elapsed().as_secs_f64());
            ok &= x.bit_errors == Some(0);
            report = Some(r);
        }
        let r = report.expect("at least one run");
        println!(
            "{{\"file\":\"{name}\",\"vertices\":{},\"patches\":{},\"capacity\":{},\"strength\":{},\"mrmsPercent\":{:.6},\"hausdorffPercent\":{:.6},\"markedDigest\":\"{digest}\",\"embedSeconds\":{:.4},\"extractSeconds\":{:.4},\"informedExtractSeconds\":{:.4},\"exact\":{ok}}}",
            r.vertices, r.patches, r.capacity, r.strength, r.mrms_percent, r.hausdorff_percent, median(embed_s), median(extract_s), median(informed_s)
        );
    }
}

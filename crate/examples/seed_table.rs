//! Prints, for each mesh given, the classic scheme's first strength (of the grid) that reads back
//! with 0 bit errors blind, with its capacity and distortion: the seed project's table.
use meshmark::pipeline::*;
fn main() {
    // The first argument is the program itself.
    for path in std::env::args().collect::<Vec<_>>().drain(1..) {
        let bytes = std::fs::read(&path).unwrap();
        let name = std::path::Path::new(&path).file_name().unwrap().to_string_lossy().to_string();
        for &s in meshmark::schemes::classic::STRENGTH_GRID {
            let opts = EmbedOptions {
                key: "seed-table".into(),
                message: "hex:0123456789abcdef".into(),
                strength: Some(s),
                scheme: Some("classic".into()),
            };
            let t = std::time::Instant::now();
            let Ok((out, r)) = embed_file(&name, &bytes, &opts) else { continue };
            let secs = t.elapsed().as_secs_f64();
            let x = extract_file(
                &name,
                &out,
                &ExtractOptions {
                    key: "seed-table".into(),
                    message: Some(opts.message.clone()),
                    scheme: opts.scheme.clone(),
                    original: None,
                },
            )
            .unwrap();
            if x.bit_errors == Some(0) {
                println!("{name}: V {} patches {} strength {s} capacity {} MRMS {:.5}% Hausdorff {:.5}% embed {secs:.2}s (native)", r.vertices, r.patches, r.capacity, r.mrms_percent, r.hausdorff_percent);
                break;
            }
        }
    }
}

//! Robustness benchmark: for each mesh given, embed at the default strength with random keys and
//! payloads, run every attack of the suite at every level, extract with and without the original,
//! and print a table of mean and max bit error rates (plus distortion and extract time), with the
//! classic scheme's row beside the robust one, then one summary table of the robust scheme over
//! all meshes (a column per mesh: informed max BER, blind max BER in brackets), in Markdown for
//! the README. `--json` prints one JSON line per cell instead; `--strength S` marks the robust
//! scheme at S instead of its default; `--suite scan` runs two levels of each attack a scan meets
//! (`SCAN`), not the whole suite, which on a 10 M-vertex mesh would take hours.

use meshmark::attack::{self, AttackSpec, STANDARD};
use meshmark::pipeline::{embed_mesh, extract_prepared, prepare_original, EmbedOptions, ExtractOptions};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha20Rng;
use std::time::Instant;

/// Two levels of each attack for scan-sized meshes, the heaviest and one lighter: the
/// subdivisions are left out (a 10 M-vertex scan would become 40 M) and so is the combination.
const SCAN: &[AttackSpec] = &[
    AttackSpec { name: "similarity", levels: &[0.0], unit: "" },
    AttackSpec { name: "noise", levels: &[0.10, 0.30], unit: "% of mean centroid distance" },
    AttackSpec { name: "smooth", levels: &[10.0, 30.0], unit: "iterations" },
    AttackSpec { name: "quantize", levels: &[10.0, 9.0], unit: "bits" },
    AttackSpec { name: "simplify", levels: &[50.0, 90.0], unit: "% of faces removed" },
    AttackSpec { name: "crop", levels: &[30.0, 50.0], unit: "% of vertices removed" },
];

/// One attack level's label with its blind and informed cells.
type Row = (String, Cell, Cell);

/// A mesh's name, welded vertex count and rows, for the summary.
type MeshRows = (String, usize, Vec<Row>);

#[derive(Clone)]
struct Cell {
    bers: Vec<f64>,
    seconds: Vec<f64>,
    detected: usize,
}

impl Cell {
    fn new() -> Cell {
        Cell { bers: Vec::new(), seconds: Vec::new(), detected: 0 }
    }
    fn mean(&self) -> f64 {
        self.bers.iter().sum::<f64>() / self.bers.len().max(1) as f64
    }
    fn max(&self) -> f64 {
        self.bers.iter().cloned().fold(0.0, f64::max)
    }
}

fn main() {
    let mut trials = 3usize;
    let mut schemes = vec!["robust".to_string(), "classic".to_string()];
    let mut only: Option<String> = None;
    let mut files = Vec::new();
    let mut json = false;
    let mut strength: Option<f64> = None;
    let mut suite = STANDARD;
    let mut args = std::env::args();
    args.next(); // the program itself
    while let Some(a) = args.next() {
        match a.as_str() {
            "--trials" => trials = args.next().and_then(|t| t.parse().ok()).unwrap_or(3),
            "--schemes" => schemes = args.next().unwrap_or_default().split(',').map(String::from).collect(),
            "--attack" => only = args.next(),
            "--json" => json = true,
            "--strength" => strength = args.next().and_then(|t| t.parse().ok()),
            "--suite" => {
                suite = match args.next().as_deref() {
                    Some("scan") => SCAN,
                    _ => STANDARD,
                }
            }
            _ => files.push(a),
        }
    }
    let mut rng = ChaCha20Rng::seed_from_u64(20261213);
    // The robust scheme's rows of every mesh, for the summary.
    let mut summary: Vec<MeshRows> = Vec::new();
    for path in &files {
        let name = std::path::Path::new(path).file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
        let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{path}: {e}"));
        let doc = meshmark::io::read(&name, &bytes).unwrap_or_else(|e| panic!("{path}: {e}"));
        let raw = doc.mesh().clone();
        for scheme in &schemes {
            let prepared = match prepare_original(&raw, Some(scheme)) {
                Ok(m) => m,
                Err(e) => {
                    eprintln!("{name} {scheme}: {e}");
                    continue;
                }
            };
            let mut rows: Vec<Row> = Vec::new();
            let mut mrms = Vec::new();
            let mut haus = Vec::new();
            for trial in 0..trials {
                let key = format!("trial-{trial}-{:x}", rng.next_u64());
                let payload = rng.next_u64();
                let message = format!("hex:{payload:016x}");
                let opts = EmbedOptions {
                    key: key.clone(),
                    message: message.clone(),
                    // The strength given applies to the robust scheme (classic's is a percentile).
                    strength: strength.filter(|_| scheme == "robust"),
                    scheme: Some(scheme.clone()),
                };
                let (positions, report) = match embed_mesh(&raw, &opts) {
                    Ok(x) => x,
                    Err(e) => {
                        eprintln!("{name} {scheme}: {e}");
                        break;
                    }
                };
                mrms.push(report.mrms_percent);
                haus.push(report.hausdorff_percent);
                let marked = meshmark::mesh::RawMesh { positions, triangles: raw.triangles.clone() };
                let mut row = 0;
                for spec in suite {
                    if only.as_deref().is_some_and(|o| o != spec.name) {
                        continue;
                    }
                    for &level in spec.levels {
                        let label = if spec.levels.len() > 1 {
                            format!("{} {}", spec.name, level)
                        } else {
                            spec.name.to_string()
                        };
                        if rows.len() <= row {
                            rows.push((label.clone(), Cell::new(), Cell::new()));
                        }
                        let attacked = match attack::apply(spec.name, level, &marked, rng.next_u64()) {
                            Ok(m) => m,
                            Err(e) => {
                                eprintln!("{name} {label}: attack failed: {e}");
                                row += 1;
                                continue;
                            }
                        };
                        // The classic scheme's blind reading needs the connectivity the mark was
                        // made on; the robust scheme's radial layer reads without it.
                        let keeps_connectivity = spec.name == "reorder" || attack::moves_vertices_only(spec.name);
                        for informed in [false, true] {
                            if !informed && !keeps_connectivity && scheme != "robust" {
                                continue;
                            }
                            let xo = ExtractOptions {
                                key: key.clone(),
                                original: None,
                                message: Some(message.clone()),
                                scheme: Some(scheme.clone()),
                            };
                            let t = Instant::now();
                            let r = extract_prepared(&attacked, informed.then_some(&prepared), &xo);
                            let secs = t.elapsed().as_secs_f64();
                            let (ber, det) = match r {
                                Ok(x) => (x.bit_errors.unwrap_or(64) as f64 / 64.0, x.detected),
                                Err(e) => {
                                    eprintln!("{name} {label}: extract failed: {e}");
                                    (0.5, false)
                                }
                            };
                            if ber > 0.2 && std::env::var("MESHMARK_DEBUG").is_ok() {
                                eprintln!("debug: {label} informed={informed} key={key} message={message} ber={ber}");
                            }
                            let cell = if informed { &mut rows[row].2 } else { &mut rows[row].1 };
                            cell.bers.push(ber);
                            cell.seconds.push(secs);
                            cell.detected += det as usize;
                        }
                        row += 1;
                    }
                }
            }
            let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
            if scheme == "robust" && !json {
                let vertices = meshmark::mesh::WeldedMesh::weld(&raw).map_or(0, |w| w.vertex_count());
                summary.push((name.clone(), vertices, rows.clone()));
            }
            if json {
                for (label, blind, informed) in &rows {
                    println!(
                        "{{\"mesh\":\"{name}\",\"scheme\":\"{scheme}\",\"attack\":\"{label}\",\"blindMean\":{:.4},\"blindMax\":{:.4},\"informedMean\":{:.4},\"informedMax\":{:.4},\"informedSeconds\":{:.3}}}",
                        blind.mean(), blind.max(), informed.mean(), informed.max(), mean(&informed.seconds)
                    );
                }
                continue;
            }
            println!();
            println!(
                "{name} — scheme {scheme}, {trials} trials, MRMS {:.4} %, Hausdorff {:.4} % of the diagonal",
                mean(&mrms),
                mean(&haus)
            );
            println!(
                "{:<24} {:>10} {:>10} {:>9} {:>12} {:>12} {:>9} {:>9}",
                "attack", "blind mean", "blind max", "det", "informed mean", "informed max", "det", "sec"
            );
            for (label, blind, informed) in &rows {
                let (bm, bx, bd) = if blind.bers.is_empty() {
                    ("—".to_string(), "—".to_string(), "—".to_string())
                } else {
                    (
                        format!("{:.3}", blind.mean()),
                        format!("{:.3}", blind.max()),
                        format!("{}/{}", blind.detected, blind.bers.len()),
                    )
                };
                println!(
                    "{:<24} {:>10} {:>10} {:>9} {:>12.3} {:>12.3} {:>6}/{:<2} {:>9.3}",
                    label,
                    bm,
                    bx,
                    bd,
                    informed.mean(),
                    informed.max(),
                    informed.detected,
                    informed.bers.len(),
                    mean(&informed.seconds)
                );
            }
        }
    }
    print_summary(&summary, trials);
}

/// The robust scheme over every mesh as one Markdown table: a row per attack level, a column per
/// mesh, each cell the informed max BER with the blind max BER in brackets where blind reading
/// applies (the attack keeps the connectivity), starred where the owner's mark was found in every
/// trial despite wrong bits.
fn print_summary(summary: &[MeshRows], trials: usize) {
    let Some((_, _, first)) = summary.first() else { return };
    let ber = |x: f64| if x == 0.0 { "0".to_string() } else { format!("{x:.2}") };
    println!();
    println!("Summary, robust scheme, {trials} trials: informed max BER (blind max BER); \\* where bits");
    println!("read wrong but the owner's mark was found in every trial by testing the message");
    println!();
    let head: Vec<String> = summary
        .iter()
        .map(|(n, v, _)| format!("{} ({}k)", n.rsplit_once('.').map_or(n.as_str(), |p| p.0), (v + 500) / 1000))
        .collect();
    println!("| attack | {} |", head.join(" | "));
    println!("| --- |{}", " ---: |".repeat(summary.len()));
    for (i, (label, _, _)) in first.iter().enumerate() {
        let cells: Vec<String> = summary
            .iter()
            .map(|(_, _, rows)| match rows.get(i) {
                Some((_, blind, informed)) if !informed.bers.is_empty() => {
                    let b = if blind.bers.is_empty() { String::new() } else { format!(" ({})", ber(blind.max())) };
                    // Bits wrong, but the owner's mark found in every trial (the message's test).
                    let found = informed.max() > 0.0 && informed.detected == informed.bers.len();
                    format!("{}{}{b}", ber(informed.max()), if found { "\\*" } else { "" })
                }
                _ => "—".to_string(),
            })
            .collect();
        println!("| {label} | {} |", cells.join(" | "));
    }
}

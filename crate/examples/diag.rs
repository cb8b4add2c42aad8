use meshmark::pipeline::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = &args[1];
    let attack = &args[2];
    let level: f64 = args[3].parse().unwrap();
    let bytes = std::fs::read(path).unwrap();
    let doc = meshmark::formats::read(path, &bytes).unwrap();
    let raw = doc.mesh().clone();
    let opts = EmbedOptions {
        key: "k".into(),
        message: "hex:0123456789abcdef".into(),
        strength: args.get(4).map(|s| s.parse().unwrap()),
        scheme: Some("robust".into()),
    };
    let (pos, rep) = embed_mesh(&raw, &opts).unwrap();
    println!("embed mrms {:.5} haus {:.5} cap {}", rep.mrms_percent, rep.hausdorff_percent, rep.capacity);
    let marked = meshmark::mesh::RawMesh { positions: pos, triangles: raw.triangles.clone() };
    for seed in 0..3 {
        let att = meshmark::attack::apply(attack, level, &marked, seed).unwrap();
        let xo = ExtractOptions { key: "k".into(), original: None, message: Some(opts.message.clone()), scheme: None };
        let x = extract_mesh(&att, Some(&raw), &xo).unwrap();
        let b = extract_mesh(&att, None, &ExtractOptions { scheme: Some("robust".into()), ..xo.clone() }).unwrap();
        println!("seed {seed}: informed errors {:?} log10p {:.1} reg {:?} overlap {:?} erased {:?} | blind errors {:?} log10p {:.1}", x.bit_errors, x.log10_p_value, x.registration_rms_percent, x.overlap, x.erased_vertices, b.bit_errors, b.log10_p_value);
    }
}

use meshmark::pipeline::*;
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bytes = std::fs::read(&args[1]).unwrap();
    let raw = meshmark::formats::read(&args[1], &bytes).unwrap().mesh().clone();
    let kk = args.get(2).cloned().unwrap_or("k".into());
    let opts = EmbedOptions {
        key: kk.clone(),
        message: args.get(3).cloned().unwrap_or("hex:0123456789abcdef".into()),
        strength: None,
        scheme: Some("robust".into()),
    };
    let (pos, _) = embed_mesh(&raw, &opts).unwrap();
    let marked = meshmark::mesh::RawMesh { positions: pos, triangles: raw.triangles.clone() };
    let key = meshmark::key::Key::from_passphrase(&kk);
    for (a, l) in
        [("quantize", 11.0), ("quantize", 10.0), ("quantize", 9.0), ("noise", 0.3), ("smooth", 10.0), ("smooth", 30.0)]
    {
        let att = meshmark::attack::apply(a, l, &marked, 1).unwrap();
        let w = meshmark::mesh::WeldedMesh::weld(&att).unwrap();
        let model = meshmark::model::Model::new_low(w, 500, meshmark::robust::harmonics_needed).unwrap();
        let pos = model.mesh.positions.clone();
        let (r, level, lnp) = meshmark::blind::read(&model, &key, &pos);
        let errs = (r.payload ^ u64::from_str_radix(&opts.message[4..], 16).unwrap()).count_ones();
        let mean_off: f64 = r.offsets.iter().sum::<f64>() / 64.0;
        let x = extract_mesh(
            &att,
            None,
            &ExtractOptions {
                key: kk.clone(),
                original: None,
                message: Some(opts.message.clone()),
                scheme: Some("robust".into()),
            },
        )
        .unwrap();
        println!("pipeline: errors {:?} log10p {:.1}", x.bit_errors, x.log10_p_value);
        println!(
            "{a} {l}: level {level} errs {errs} lnp {lnp:.1} mean offset {mean_off:.3} verts {}",
            model.mesh.vertex_count()
        );
    }
}

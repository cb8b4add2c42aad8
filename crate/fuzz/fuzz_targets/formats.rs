//! libFuzzer target for `meshmark::io`: every input goes to each reader (by extension) and
//! to detection by content; a file that reads must write back byte-identical, and a write of
//! moved positions must read back with the same faces. Any panic or huge allocation is a bug.

#![no_main]

use libfuzzer_sys::fuzz_target;
use meshmark::io;

fuzz_target!(|data: &[u8]| {
    for name in ["", "f.obj", "f.ply", "f.off", "f.stl", "f.glb", "f.gltf"] {
        let Ok(doc) = io::read(name, data) else {
            continue;
        };
        let m = doc.mesh();
        let n = m.positions.len();
        assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < n));
        assert!(m.positions.iter().flatten().all(|c| c.is_finite()));
        assert_eq!(doc.write(&m.positions).unwrap(), data, "round trip");
        let moved: Vec<[f64; 3]> = m
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                if i % 2 == 0 {
                    [p[0] + 0.25, p[1] * 0.5, -p[2]]
                } else {
                    *p
                }
            })
            .collect();
        let out = doc.write(&moved).unwrap();
        // Re-read as the kind it was read as (content detection is a guess a changed
        // coordinate may sway, e.g. a NUL-laden text whose new length is 84 + 50·n).
        let again_name = format!("again.{}", doc.kind().extension());
        let again = io::read(&again_name, &out).expect("a written file reads back");
        assert_eq!(again.kind(), doc.kind());
        assert_eq!(again.mesh().triangles, m.triangles);
        assert_eq!(again.mesh().positions.len(), n);
    }
});

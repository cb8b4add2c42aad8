//! Vertex correspondence for informed extraction of an unregistered suspect: for every original
//! vertex, the nearest suspect vertex (a uniform hash grid sized to the point density).

use crate::mesh::dist2;
use std::collections::HashMap;

/// For each `target` point, the position of the nearest `source` point.
pub fn nearest_vertices(targets: &[[f64; 3]], source: &[[f64; 3]]) -> Vec<[f64; 3]> {
    if source.is_empty() {
        return targets.to_vec();
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in source {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let volume: f64 = (0..3).map(|k| (hi[k] - lo[k]).max(1e-12)).product();
    let cell = (volume / source.len() as f64).cbrt().max(1e-12) * 2.0;
    let key = |p: &[f64; 3]| -> (i64, i64, i64) {
        (
            ((p[0] - lo[0]) / cell).floor() as i64,
            ((p[1] - lo[1]) / cell).floor() as i64,
            ((p[2] - lo[2]) / cell).floor() as i64,
        )
    };
    let mut grid: HashMap<(i64, i64, i64), Vec<u32>> = HashMap::new();
    for (i, p) in source.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i as u32);
    }
    targets
        .iter()
        .map(|t| {
            let (cx, cy, cz) = key(t);
            let mut best = (f64::INFINITY, 0u32);
            let mut r = 1i64;
            loop {
                for x in cx - r..=cx + r {
                    for y in cy - r..=cy + r {
                        for z in cz - r..=cz + r {
                            if let Some(list) = grid.get(&(x, y, z)) {
                                for &i in list {
                                    let d = dist2(*t, source[i as usize]);
                                    if d < best.0 || (d == best.0 && i < best.1) {
                                        best = (d, i);
                                    }
                                }
                            }
                        }
                    }
                }
                // Points beyond ring r are at least r·cell away.
                if best.0 <= ((r as f64) * cell).powi(2) || r > 64 {
                    break;
                }
                r *= 2;
            }
            if best.0.is_finite() {
                source[best.1 as usize]
            } else {
                *t
            }
        })
        .collect()
}

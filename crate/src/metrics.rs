//! Distortion measures, as percentages of the original's bounding-box diagonal: MRMS (root mean
//! square vertex displacement), maximum displacement, and the symmetric Hausdorff distance
//! between the two surfaces.

use crate::mesh::{dist2, Adjacency};
use crate::spatial::closest_point_on_triangle;

/// Distortion between an original and a marked copy with the same connectivity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Distortion {
    /// RMS vertex displacement, % of the diagonal.
    pub mrms_percent: f64,
    /// Largest vertex displacement, % of the diagonal.
    pub max_displacement_percent: f64,
    /// Symmetric Hausdorff distance between the surfaces, % of the diagonal.
    pub hausdorff_percent: f64,
}

/// Measures the distortion of `marked` against `original` (same welded vertices and triangles).
///
/// The Hausdorff distance is exact for displacements smaller than the surrounding edges: each
/// vertex's distance to the other surface is taken over the faces of its two-ring, where its
/// nearest point lies when the mark moves vertices by a small fraction of an edge.
pub fn distortion(original: &[[f64; 3]], marked: &[[f64; 3]], triangles: &[[u32; 3]], diagonal: f64) -> Distortion {
    let n = original.len().max(1);
    let mut sum = 0.0;
    let mut max: f64 = 0.0;
    for (a, b) in original.iter().zip(marked) {
        let d = dist2(*a, *b);
        sum += d;
        max = max.max(d);
    }
    let adj = Adjacency::from_triangles(original.len(), triangles);
    let faces = vertex_faces(original.len(), triangles);
    let one_way = |from: &[[f64; 3]], to: &[[f64; 3]]| -> f64 {
        let mut worst: f64 = 0.0;
        let mut ring: Vec<u32> = Vec::new();
        for (v, p) in from.iter().enumerate() {
            ring.clear();
            ring.extend(&faces[v]);
            for &u in adj.row(v) {
                ring.extend(&faces[u as usize]);
            }
            let mut best = f64::INFINITY;
            for &f in &ring {
                let t = triangles[f as usize];
                let q = closest_point_on_triangle(*p, to[t[0] as usize], to[t[1] as usize], to[t[2] as usize]);
                best = best.min(dist2(*p, q));
            }
            if best.is_finite() {
                worst = worst.max(best);
            }
        }
        worst.sqrt()
    };
    let h = one_way(marked, original).max(one_way(original, marked));
    let pct = |x: f64| {
        if diagonal > 0.0 {
            100.0 * x / diagonal
        } else {
            0.0
        }
    };
    Distortion {
        mrms_percent: pct((sum / n as f64).sqrt()),
        max_displacement_percent: pct(max.sqrt()),
        hausdorff_percent: pct(h),
    }
}

/// Faces around each vertex.
pub fn vertex_faces(n: usize, triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut out = vec![Vec::new(); n];
    for (f, t) in triangles.iter().enumerate() {
        for &v in t {
            out[v as usize].push(f as u32);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distortion_of_a_normal_bump() {
        let pos = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]];
        let tris = vec![[0, 1, 2], [1, 3, 2]];
        let mut moved = pos.clone();
        moved[0][2] = 0.01;
        let d = distortion(&pos, &moved, &tris, 2f64.sqrt());
        assert!((d.max_displacement_percent - 100.0 * 0.01 / 2f64.sqrt()).abs() < 1e-9);
        assert!((d.mrms_percent - 100.0 * (0.0001f64 / 4.0).sqrt() / 2f64.sqrt()).abs() < 1e-9);
        assert!(d.hausdorff_percent > 0.0 && d.hausdorff_percent <= d.max_displacement_percent + 1e-12);
    }
}

//! Distortion measures, as percentages of the original's bounding-box diagonal: MRMS (root mean
//! square vertex displacement), maximum displacement, and the symmetric Hausdorff distance
//! between the two surfaces.

use super::adjacency::{Adjacency, VertexFaces};
use crate::mesh::spatial::closest_point_on_triangle;
use crate::numeric::minmax;
use crate::numeric::vec3::dist2;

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

/// Measures the distortion of `marked` against `original` (same welded vertices and triangles,
/// whose vertex adjacency is `adj`).
///
/// The Hausdorff distance is exact for displacements smaller than the surrounding edges: each
/// vertex's distance to the other surface is taken over the faces of its two-ring, where its
/// nearest point lies when the mark moves vertices by a small fraction of an edge.
pub fn distortion(
    original: &[[f64; 3]],
    marked: &[[f64; 3]],
    triangles: &[[u32; 3]],
    adj: &Adjacency,
    diagonal: f64,
) -> Distortion {
    let n = original.len().max(1);
    let mut sum = 0.0;
    let mut max: f64 = 0.0;
    for (a, b) in original.iter().zip(marked) {
        let d = dist2(*a, *b);
        sum += d;
        max = max.max(d);
    }
    let faces = VertexFaces::new(original.len(), triangles);
    // Both directions in one sweep over the two-ring faces of each vertex, each face once (a
    // face is in the rings of three vertices and of their neighbours: the stamp skips repeats).
    let mut stamp = vec![u32::MAX; triangles.len()];
    let mut worst = [0.0f64; 2];
    for v in 0..original.len() {
        let mut best = [f64::INFINITY; 2];
        // The vertex's own faces come first and usually bring both distances under the worst so
        // far; then no other face can change the maximum, and the rest of the ring is skipped
        // (the result is the same, bit for bit).
        let ring = std::iter::once(v as u32).chain(adj.row(v).iter().copied());
        'ring: for u in ring {
            for &f in faces.of(u as usize) {
                if best[0] <= worst[0] && best[1] <= worst[1] {
                    break 'ring;
                }
                if stamp[f as usize] == v as u32 {
                    continue;
                }
                stamp[f as usize] = v as u32;
                let t = triangles[f as usize];
                let [a, b, c] = t.map(|i| i as usize);
                let q = closest_point_on_triangle(marked[v], original[a], original[b], original[c]);
                best[0] = minmax::min(best[0], dist2(marked[v], q));
                let q = closest_point_on_triangle(original[v], marked[a], marked[b], marked[c]);
                best[1] = minmax::min(best[1], dist2(original[v], q));
            }
        }
        for (w, b) in worst.iter_mut().zip(best) {
            if b.is_finite() {
                *w = w.max(b);
            }
        }
    }
    let h = worst[0].max(worst[1]).sqrt();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distortion_of_a_normal_bump() {
        let pos = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]];
        let tris = vec![[0, 1, 2], [1, 3, 2]];
        let mut moved = pos.clone();
        moved[0][2] = 0.01;
        let adj = Adjacency::from_triangles(4, &tris);
        let d = distortion(&pos, &moved, &tris, &adj, 2f64.sqrt());
        assert!((d.max_displacement_percent - 100.0 * 0.01 / 2f64.sqrt()).abs() < 1e-9);
        assert!((d.mrms_percent - 100.0 * (0.0001f64 / 4.0).sqrt() / 2f64.sqrt()).abs() < 1e-9);
        assert!(d.hausdorff_percent > 0.0 && d.hausdorff_percent <= d.max_displacement_percent + 1e-12);
    }

    /// The early exit must not change the Hausdorff distance: compared, bit for bit, with every
    /// face of every ring on a real mesh moved by a keyed pseudo-random field.
    #[test]
    fn early_exit_gives_the_exhaustive_hausdorff() {
        let m = crate::io::fixtures::fixture("cow.obj");
        let adj = m.adjacency();
        let diag = m.bbox_diagonal();
        let moved: Vec<[f64; 3]> = m
            .positions
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let s = (i as f64 * 12.9898).sin() * 43_758.545_3;
                let r = (s - s.floor() - 0.5) * 1e-3 * diag;
                [p[0] + r, p[1] - 0.5 * r, p[2] + 0.25 * r]
            })
            .collect();
        let fast = distortion(&m.positions, &moved, &m.triangles, &adj, diag);
        let faces = VertexFaces::new(m.positions.len(), &m.triangles);
        let mut worst = [0.0f64; 2];
        for v in 0..m.positions.len() {
            let mut best = [f64::INFINITY; 2];
            for u in std::iter::once(v as u32).chain(adj.row(v).iter().copied()) {
                for &f in faces.of(u as usize) {
                    let [a, b, c] = m.triangles[f as usize].map(|i| i as usize);
                    let (o, k) = (&m.positions, &moved);
                    best[0] = best[0].min(dist2(k[v], closest_point_on_triangle(k[v], o[a], o[b], o[c])));
                    best[1] = best[1].min(dist2(o[v], closest_point_on_triangle(o[v], k[a], k[b], k[c])));
                }
            }
            worst = [worst[0].max(best[0]), worst[1].max(best[1])];
        }
        let h = 100.0 * worst[0].max(worst[1]).sqrt() / diag;
        assert_eq!(fast.hausdorff_percent.to_bits(), h.to_bits());
        assert!(h > 0.0);
    }
}

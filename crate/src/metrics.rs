//! Distortion measures, as percentages of the original's bounding-box diagonal: MRMS (root mean
//! square vertex displacement), maximum displacement, and the symmetric Hausdorff distance
//! between the two surfaces.

use crate::mesh::{add, dist2, dot, scale, sub, Adjacency};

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
pub fn distortion(
    original: &[[f64; 3]],
    marked: &[[f64; 3]],
    triangles: &[[u32; 3]],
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
                let q = closest_point_on_triangle(
                    *p,
                    to[t[0] as usize],
                    to[t[1] as usize],
                    to[t[2] as usize],
                );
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

/// The point of triangle `abc` nearest `p` (Ericson, Real-Time Collision Detection, 5.1.5).
pub fn closest_point_on_triangle(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return add(a, scale(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return add(a, scale(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return add(b, scale(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    }
    let denom = va + vb + vc;
    if denom == 0.0 {
        // Degenerate triangle: nearest of its vertices.
        return [a, b, c]
            .into_iter()
            .min_by(|x, y| dist2(p, *x).total_cmp(&dist2(p, *y)))
            .unwrap_or(a);
    }
    let v = vb / denom;
    let w = vc / denom;
    add(a, add(scale(ab, v), scale(ac, w)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closest_point_regions() {
        let (a, b, c) = ([0., 0., 0.], [1., 0., 0.], [0., 1., 0.]);
        let inside = closest_point_on_triangle([0.2, 0.2, 1.0], a, b, c);
        assert!(dist2(inside, [0.2, 0.2, 0.0]) < 1e-24);
        assert_eq!(closest_point_on_triangle([-1., -1., 0.], a, b, c), a);
        assert_eq!(
            closest_point_on_triangle([0.5, -1., 0.], a, b, c),
            [0.5, 0.0, 0.0]
        );
        assert_eq!(
            closest_point_on_triangle([1., 1., 0.], a, b, c),
            [0.5, 0.5, 0.0]
        );
    }

    #[test]
    fn distortion_of_a_normal_bump() {
        let pos = vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [1., 1., 0.]];
        let tris = vec![[0, 1, 2], [1, 3, 2]];
        let mut moved = pos.clone();
        moved[0][2] = 0.01;
        let d = distortion(&pos, &moved, &tris, 2f64.sqrt());
        assert!((d.max_displacement_percent - 100.0 * 0.01 / 2f64.sqrt()).abs() < 1e-9);
        assert!((d.mrms_percent - 100.0 * (0.0001f64 / 4.0).sqrt() / 2f64.sqrt()).abs() < 1e-9);
        assert!(
            d.hausdorff_percent > 0.0 && d.hausdorff_percent <= d.max_displacement_percent + 1e-12
        );
    }
}

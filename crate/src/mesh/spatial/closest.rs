//! Exact point and line tests against one triangle: the closest point on it (Ericson) and where
//! a line meets it (Möller–Trumbore with a slack, so a line through a shared edge hits one of the
//! triangles there). The BVH's queries are these tests, pruned.

use crate::numeric::vec3::{add, cross, dot, scale, sub};

/// Relative slack of the line/triangle test, so a line through a shared edge or vertex is not
/// missed by both neighbouring triangles because of rounding.
pub(super) const LINE_EPS: f64 = 1e-9;

/// Where the line `o + t·d` meets the triangle `abc`: its parameter `t`, or `None` when the line
/// misses it or runs within about 1e-12 rad of its plane. Möller–Trumbore without back-face
/// culling, with a relative slack of 1e-9 on the barycentric coordinates so that a line through
/// a shared edge or vertex hits at least one of the triangles there. This is the exact test
/// [`TriangleBvh::line_nearest`](super::TriangleBvh::line_nearest) applies.
pub fn line_triangle(o: [f64; 3], d: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<f64> {
    line_triangle_n(o, d, dot(d, d).sqrt(), a, b, c)
}

pub(super) fn line_triangle_n(
    o: [f64; 3],
    d: [f64; 3],
    dlen: f64,
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
) -> Option<f64> {
    let e1 = sub(b, a);
    let e2 = sub(c, a);
    let pv = cross(d, e2);
    let det = dot(e1, pv);
    let n = cross(e1, e2);
    let nlen = dot(n, n).sqrt();
    // |det| = |d·n|: reject lines within ~1e-12 rad of the plane and degenerate triangles.
    if nlen == 0.0 || det.abs() <= 1e-12 * nlen * dlen {
        return None;
    }
    let inv = 1.0 / det;
    let s = sub(o, a);
    let u = dot(s, pv) * inv;
    if !(-LINE_EPS..=1.0 + LINE_EPS).contains(&u) {
        return None;
    }
    let q = cross(s, e1);
    let v = dot(d, q) * inv;
    if v < -LINE_EPS || u + v > 1.0 + LINE_EPS {
        return None;
    }
    Some(dot(e2, q) * inv)
}

/// Closest point to `p` on the segment `[a, b]`.
fn closest_on_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    if l2 <= 0.0 {
        return a;
    }
    let t = (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0);
    add(a, scale(ab, t))
}

/// Closest point to `p` on the triangle `abc` (Ericson, "Real-Time Collision Detection", 5.1.5),
/// with degenerate (zero-area) triangles handled as their edges.
#[inline]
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
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 && d1 - d3 > 0.0 {
        return add(a, scale(ab, d1 / (d1 - d3)));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 && d2 - d6 > 0.0 {
        return add(a, scale(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    let (e43, e56) = (d4 - d3, d5 - d6);
    if va <= 0.0 && e43 >= 0.0 && e56 >= 0.0 && e43 + e56 > 0.0 {
        return add(b, scale(sub(c, b), e43 / (e43 + e56)));
    }
    let denom = va + vb + vc;
    if denom > 0.0 && va >= 0.0 && vb >= 0.0 && vc >= 0.0 {
        let v = vb / denom;
        let w = vc / denom;
        return add(a, add(scale(ab, v), scale(ac, w)));
    }
    // Degenerate triangle (or rounding at a region border): best of the three edges.
    let cands = [closest_on_segment(p, a, b), closest_on_segment(p, b, c), closest_on_segment(p, c, a)];
    let mut best = cands[0];
    let mut bd = f64::INFINITY;
    for q in cands {
        let d = sub(q, p);
        let d2 = dot(d, d);
        if d2 < bd {
            bd = d2;
            best = q;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triangle_regions() {
        let (a, b, c) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
        assert_eq!(closest_point_on_triangle([-1.0, -1.0, 1.0], a, b, c), a);
        assert_eq!(closest_point_on_triangle([2.0, -0.5, 0.0], a, b, c), b);
        assert_eq!(closest_point_on_triangle([0.25, 0.25, 3.0], a, b, c), [0.25, 0.25, 0.0]);
        assert_eq!(closest_point_on_triangle([0.5, -1.0, 0.0], a, b, c), [0.5, 0.0, 0.0]);
        let q = closest_point_on_triangle([1.0, 1.0, 0.0], a, b, c);
        assert!((q[0] - 0.5).abs() < 1e-15 && (q[1] - 0.5).abs() < 1e-15);
        // Degenerate: all three corners on a line.
        let q = closest_point_on_triangle([0.5, 1.0, 0.0], a, b, [2.0, 0.0, 0.0]);
        assert_eq!(q, [0.5, 0.0, 0.0]);
    }
}

//! A bounding-volume hierarchy over triangles, its leaves runs of the Morton order of their boxes'
//! centres: closest point of the surface (within a bound, from a hint) and nearest hit of a line
//! (both ways, optionally filtered). Built and searched iteratively, so a million triangles cannot
//! overflow the wasm stack.

use super::closest::{closest_point_on_triangle, line_triangle_n, LINE_EPS};
use super::order::morton_sorted;
use super::query::{better, STACK};
use crate::numeric::minmax;
use crate::numeric::vec3::{add, dot, scale, sub};

/// Triangles per BVH leaf below which a node is never split.
const BVH_LEAF: usize = 4;

/// Squared distance from `p` to the box `[lo, hi]` (0 inside), in `f64`.
#[inline]
fn box_dist2(lo: &[f32; 3], hi: &[f32; 3], p: [f64; 3]) -> f64 {
    let (lo, hi) = (lo.map(f64::from), hi.map(f64::from));
    let mut d = 0.0;
    for k in 0..3 {
        let e = if p[k] < lo[k] {
            lo[k] - p[k]
        } else if p[k] > hi[k] {
            p[k] - hi[k]
        } else {
            0.0
        };
        d += e * e;
    }
    d
}

/// The closest point of a surface to a query point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Index of the triangle (in the input list) the point lies on.
    pub triangle: u32,
    /// The point.
    pub point: [f64; 3],
    /// Squared distance from the query point.
    pub distance2: f64,
}

/// Where a line `origin + t·dir` meets a triangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineHit {
    /// Index of the triangle hit (in the input list).
    pub triangle: u32,
    /// Line parameter of the hit (negative: behind the origin).
    pub t: f64,
    /// `origin + t·dir`.
    pub point: [f64; 3],
}

/// A node's box is kept in `f32`, rounded outwards and widened by the line test's slack (so it
/// still holds its triangles and prunes no answer): 32 bytes a node, so the two children a query
/// opens together share a cache line or two, where `f64` boxes took 112 bytes; queries are bound
/// by these loads on large meshes.
#[derive(Debug, Clone)]
#[repr(C, align(32))]
struct BvhNode {
    lo: [f32; 3],
    hi: [f32; 3],
    /// Leaf: first triangle (leaf order); internal: left child (the right one follows it).
    first: u32,
    /// Triangles in the leaf; 0 for an internal node.
    count: u32,
}

/// A bounding-volume hierarchy over triangles, split along the Morton order of their boxes'
/// centres.
#[derive(Debug, Clone)]
pub struct TriangleBvh {
    nodes: Vec<BvhNode>,
    /// Corner positions of each triangle, in leaf order (copied so a query touches one array).
    tris: Vec<[[f64; 3]; 3]>,
    /// Input index of each leaf-order triangle.
    ids: Vec<u32>,
    /// Leaf-order position of each input triangle (for hinted queries).
    rank: Vec<u32>,
}

/// The largest `f32` not above `x` (for a lower box bound).
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f as f64 > x {
        f.next_down()
    } else {
        f
    }
}

/// The smallest `f32` not below `x` (for an upper box bound).
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        f.next_up()
    } else {
        f
    }
}

/// A box in `f32` while the hierarchy is built.
#[derive(Clone, Copy)]
struct Bounds {
    lo: [f32; 3],
    hi: [f32; 3],
}

impl Bounds {
    const EMPTY: Bounds = Bounds { lo: [f32::INFINITY; 3], hi: [f32::NEG_INFINITY; 3] };
    fn grow(&mut self, lo: &[f32; 3], hi: &[f32; 3]) {
        for k in 0..3 {
            self.lo[k] = minmax::min(self.lo[k], lo[k]);
            self.hi[k] = minmax::max(self.hi[k], hi[k]);
        }
    }
}

impl TriangleBvh {
    /// Builds the hierarchy over `triangles` (indices into `positions`).
    pub fn new(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> TriangleBvh {
        let n = triangles.len();
        // Boxes in `f32`, rounded outwards: they only guide and bound the queries, so the
        // widening by at most an `f32` rounding changes no answer.
        let boxes: Vec<([f32; 3], [f32; 3])> = triangles
            .iter()
            .map(|t| {
                let (lo, hi) = minmax::bounds(&t.map(|i| positions[i as usize]));
                (lo.map(f32_down), hi.map(f32_up))
            })
            .collect();
        let centres: Vec<[f64; 3]> =
            boxes.iter().map(|(lo, hi)| [0, 1, 2].map(|k| 0.5 * (f64::from(lo[k]) + f64::from(hi[k])))).collect();
        // Leaf order is the Morton order of the box centres; every node is a run of it.
        let keyed = morton_sorted(&centres);
        let ids: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
        let mut nodes: Vec<BvhNode> = Vec::with_capacity(2 * n / BVH_LEAF + 1);
        // (node, start, end) of runs still to split.
        let mut stack: Vec<(usize, usize, usize)> = Vec::new();
        if n > 0 {
            nodes.push(BvhNode { lo: [0.0; 3], hi: [0.0; 3], first: 0, count: n as u32 });
            stack.push((0, 0, n));
        }
        while let Some((ni, s, e)) = stack.pop() {
            let count = e - s;
            if count <= BVH_LEAF {
                nodes[ni].first = s as u32;
                nodes[ni].count = count as u32;
                continue;
            }
            // Split where the run's codes first differ (an octree cell boundary); a run of one
            // cell splits in half, so the depth stays at most 30 + log2 of the count.
            let (a, b) = (keyed[s].0, keyed[e - 1].0);
            let mid = if a == b {
                s + count / 2
            } else {
                let bit = 1u64 << (63 - (a ^ b).leading_zeros());
                s + keyed[s..e].partition_point(|&(c, _)| c & bit == 0)
            };
            let left = nodes.len();
            nodes[ni].first = left as u32;
            nodes[ni].count = 0;
            for _ in 0..2 {
                nodes.push(BvhNode { lo: [0.0; 3], hi: [0.0; 3], first: 0, count: 0 });
            }
            stack.push((left + 1, mid, e));
            stack.push((left, s, mid));
        }
        // Children are created after their parent, so one backward pass sets every box.
        for ni in (0..nodes.len()).rev() {
            let mut b = Bounds::EMPTY;
            let nd = &nodes[ni];
            if nd.count > 0 {
                for j in nd.first..nd.first + nd.count {
                    let (lo, hi) = &boxes[ids[j as usize] as usize];
                    b.grow(lo, hi);
                }
            } else {
                for c in [nd.first as usize, nd.first as usize + 1] {
                    let (lo, hi) = (nodes[c].lo, nodes[c].hi);
                    b.grow(&lo, &hi);
                }
            }
            nodes[ni].lo = b.lo;
            nodes[ni].hi = b.hi;
        }
        // Widened once here rather than in every line query: the triangle test accepts hits up
        // to LINE_EPS outside a triangle, and those must not be pruned. Computed from the boxes
        // of the children, not their widened ones, so the widening does not compound.
        for node in &mut nodes {
            let (lo, hi) = (node.lo.map(f64::from), node.hi.map(f64::from));
            for k in 0..3 {
                let pad = 10.0 * LINE_EPS * (hi[k] - lo[k]) + 1e-300;
                node.lo[k] = f32_down(lo[k] - pad);
                node.hi[k] = f32_up(hi[k] + pad);
            }
        }
        let tris = ids.iter().map(|&id| triangles[id as usize].map(|i| positions[i as usize])).collect();
        let mut rank = vec![0u32; n];
        for (j, &id) in ids.iter().enumerate() {
            rank[id as usize] = j as u32;
        }
        TriangleBvh { nodes, tris, ids, rank }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.ids.len()
    }

    /// Depth of the hierarchy (1 for a single leaf, 0 when empty); at most 31 + log2 of
    /// the triangle count by construction, well inside the traversal stack.
    pub fn depth(&self) -> usize {
        let mut deepest = 0;
        let mut stack = vec![(0usize, 1usize)];
        while let Some((ni, d)) = stack.pop() {
            let Some(n) = self.nodes.get(ni) else { break };
            deepest = deepest.max(d);
            if n.count == 0 {
                stack.push((n.first as usize, d + 1));
                stack.push((n.first as usize + 1, d + 1));
            }
        }
        deepest
    }

    /// True when there is no triangle.
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// The closest point of the surface to `p`; ties go to the smallest triangle index.
    /// `None` only for an empty hierarchy.
    pub fn closest_point(&self, p: [f64; 3]) -> Option<SurfacePoint> {
        self.closest_point_within(p, f64::INFINITY)
    }

    /// Like [`TriangleBvh::closest_point`], but only points with squared distance `<= max_d2`
    /// count (a tight bound makes the query much faster).
    pub fn closest_point_within(&self, p: [f64; 3], max_d2: f64) -> Option<SurfacePoint> {
        let best = SurfacePoint { triangle: u32::MAX, point: [0.0; 3], distance2: max_d2 };
        self.closest_from(p, best)
    }

    /// Like [`TriangleBvh::closest_point_within`], starting from the triangle `hint` (e.g. the
    /// answer for a nearby point): its distance bounds the search from the start, so far fewer
    /// nodes are opened, and the answer is the same as without the hint.
    pub fn closest_point_hinted(&self, p: [f64; 3], max_d2: f64, hint: u32) -> Option<SurfacePoint> {
        let mut best = SurfacePoint { triangle: u32::MAX, point: [0.0; 3], distance2: max_d2 };
        if let Some(&j) = self.rank.get(hint as usize) {
            // What a leaf does, so the hint competes exactly as it would there.
            self.offer_triangle(p, j as usize, &mut best);
        }
        self.closest_from(p, best)
    }

    /// Makes leaf-order triangle `j` the best when its closest point to `p` beats `best`.
    #[inline]
    fn offer_triangle(&self, p: [f64; 3], j: usize, best: &mut SurfacePoint) {
        let [a, b, c] = self.tris[j];
        let q = closest_point_on_triangle(p, a, b, c);
        let d = sub(q, p);
        let d2 = dot(d, d);
        if better(d2, self.ids[j], best.distance2, best.triangle) {
            *best = SurfacePoint { triangle: self.ids[j], point: q, distance2: d2 };
        }
    }

    /// Depth-first search for a triangle better than `best` (nearer child first). Each stack
    /// entry carries its box distance, computed once when its parent is opened, so a child is
    /// never pushed (nor its box re-read) when it cannot beat the bound; a subtree is skipped
    /// only when its box is strictly farther than the best, so ties are always seen.
    fn closest_from(&self, p: [f64; 3], mut best: SurfacePoint) -> Option<SurfacePoint> {
        if self.nodes.is_empty() {
            return None;
        }
        let root = &self.nodes[0];
        let mut stack = [(0u32, 0.0f64); STACK];
        stack[0] = (0, box_dist2(&root.lo, &root.hi, p));
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let (ni, lb) = stack[sp];
            if lb > best.distance2 {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.count > 0 {
                for j in n.first as usize..(n.first + n.count) as usize {
                    self.offer_triangle(p, j, &mut best);
                }
            } else {
                let (l, r) = (n.first, n.first + 1);
                let dl = box_dist2(&self.nodes[l as usize].lo, &self.nodes[l as usize].hi, p);
                let dr = box_dist2(&self.nodes[r as usize].lo, &self.nodes[r as usize].hi, p);
                let ((near, dn), (far, df)) = if dl <= dr { ((l, dl), (r, dr)) } else { ((r, dr), (l, dl)) };
                if df <= best.distance2 {
                    stack[sp] = (far, df);
                    sp += 1;
                }
                if dn <= best.distance2 {
                    stack[sp] = (near, dn);
                    sp += 1;
                }
            }
        }
        (best.triangle != u32::MAX).then_some(best)
    }

    /// The hit of the line `origin + t·dir` with the smallest `|t|`, `|t| <= max_t`, looking both
    /// ways; ties go to the smallest triangle index. `dir` need not be unit length.
    pub fn line_nearest(&self, origin: [f64; 3], dir: [f64; 3], max_t: f64) -> Option<LineHit> {
        self.line_nearest_filtered(origin, dir, max_t, |_, _| true)
    }

    /// Like [`TriangleBvh::line_nearest`], counting only hits for which `accept(triangle, t)`.
    pub fn line_nearest_filtered(
        &self,
        origin: [f64; 3],
        dir: [f64; 3],
        max_t: f64,
        accept: impl Fn(u32, f64) -> bool,
    ) -> Option<LineHit> {
        if self.nodes.is_empty() || max_t.is_nan() || max_t < 0.0 {
            return None;
        }
        let dlen = dot(dir, dir).sqrt();
        if dlen == 0.0 || !dlen.is_finite() {
            return None;
        }
        let mut best_abs = max_t;
        let mut best_t = 0.0;
        let mut best_id = u32::MAX;
        let inv = dir.map(|d| if d == 0.0 { 0.0 } else { 1.0 / d });
        let slab = |n: &BvhNode| line_box(&n.lo, &n.hi, origin, dir, inv, max_t);
        // As in `closest_from`: entries carry their smallest |t|, children that cannot beat the
        // best hit are never pushed, and equal |t| is kept for the tie-break by index.
        let mut stack = [(0u32, 0.0f64); STACK];
        match slab(&self.nodes[0]) {
            Some(m) => stack[0] = (0, m),
            None => return None,
        }
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let (ni, m) = stack[sp];
            if m > best_abs {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.count > 0 {
                for j in n.first as usize..(n.first + n.count) as usize {
                    let [a, b, c] = self.tris[j];
                    if let Some(t) = line_triangle_n(origin, dir, dlen, a, b, c) {
                        let at = t.abs();
                        if at <= max_t && better(at, self.ids[j], best_abs, best_id) && accept(self.ids[j], t) {
                            best_abs = at;
                            best_t = t;
                            best_id = self.ids[j];
                        }
                    }
                }
            } else {
                let (l, r) = (n.first, n.first + 1);
                let dl = slab(&self.nodes[l as usize]).unwrap_or(f64::INFINITY);
                let dr = slab(&self.nodes[r as usize]).unwrap_or(f64::INFINITY);
                let ((near, dn), (far, df)) = if dl <= dr { ((l, dl), (r, dr)) } else { ((r, dr), (l, dl)) };
                if df <= best_abs {
                    stack[sp] = (far, df);
                    sp += 1;
                }
                if dn <= best_abs {
                    stack[sp] = (near, dn);
                    sp += 1;
                }
            }
        }
        (best_id != u32::MAX).then(|| LineHit { triangle: best_id, t: best_t, point: add(origin, scale(dir, best_t)) })
    }
}

/// Smallest `|t|` with `origin + t·dir` in the box (a node's, already widened by the triangle
/// test's slack) and `|t| <= max_t`, or `None`; `inv` holds `1 / dir` per axis (computed once
/// per query; unused where `dir` is 0).
#[inline]
fn line_box(lo: &[f32; 3], hi: &[f32; 3], origin: [f64; 3], dir: [f64; 3], inv: [f64; 3], max_t: f64) -> Option<f64> {
    let (lo, hi) = (lo.map(f64::from), hi.map(f64::from));
    let mut t0 = -max_t;
    let mut t1 = max_t;
    for k in 0..3 {
        if dir[k] == 0.0 {
            if origin[k] < lo[k] || origin[k] > hi[k] {
                return None;
            }
            continue;
        }
        let mut a = (lo[k] - origin[k]) * inv[k];
        let mut b = (hi[k] - origin[k]) * inv[k];
        if a > b {
            std::mem::swap(&mut a, &mut b);
        }
        t0 = minmax::max(t0, a);
        t1 = minmax::min(t1, b);
        if t0 > t1 {
            return None;
        }
    }
    Some(if t0 <= 0.0 && t1 >= 0.0 { 0.0 } else { t0.abs().min(t1.abs()) })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_through_shared_vertex_hits() {
        let pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]];
        let bvh = TriangleBvh::new(&pos, &[[0, 1, 2], [0, 2, 3]]);
        let h = bvh.line_nearest([0.0, 0.0, 0.5], [0.0, 0.0, 1.0], 1.0).unwrap();
        assert_eq!(h.triangle, 0);
        assert_eq!(h.t, -0.5);
        assert!(bvh.line_nearest([0.0, 0.0, 0.5], [0.0, 0.0, 1.0], 0.4).is_none());
    }
}

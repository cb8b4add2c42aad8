//! Spatial indexes: a kd-tree over points (nearest and k nearest neighbours) and a bounding-volume
//! hierarchy over triangles (closest point on the surface, nearest hit of a line). Builds and
//! queries are iterative (no recursion, so 1M triangles cannot overflow the wasm stack), and every
//! query breaks ties by index, so results never depend on traversal order.

use crate::mesh::{add, cross, dot, scale, sub};
use crate::numeric::minmax;

/// Points per kd-tree leaf: small enough to prune well, large enough to keep the tree shallow.
const KD_LEAF: usize = 8;
/// Triangles per BVH leaf below which a node is never split.
const BVH_LEAF: usize = 4;
/// Traversal stack size. The kd-tree is balanced (depth ≤ log2 n) and the BVH's depth is at most
/// 30 (the Morton code's bits) + log2 n; a depth-first traversal holds at most depth + 1 entries.
const STACK: usize = 128;
/// Relative slack of the line/triangle test, so a line through a shared edge or vertex is not
/// missed by both neighbouring triangles because of rounding.
const LINE_EPS: f64 = 1e-9;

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

/// Squared distance between two points: the one formula of the kd-tree, so a hint's bound is
/// exactly the distance its leaf would compute.
#[inline]
fn dist2(p: [f64; 3], q: [f64; 3]) -> f64 {
    (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)
}

/// Index of the largest extent (the lowest index on ties).
fn widest(ext: [f64; 3]) -> usize {
    if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    }
}

/// Compares `(d2, id)` pairs lexicographically: the fixed tie-break of every query.
fn better(d2: f64, id: u32, best_d2: f64, best_id: u32) -> bool {
    d2 < best_d2 || (d2 == best_d2 && id < best_id)
}

/// Indices of `points` in Morton (Z-curve) order of their cells on a 1024³ grid over their
/// bounding box, ties by index: consecutive points are near each other, so queries made in this
/// order find the nodes they share still in cache.
pub fn spatial_order(points: &[[f64; 3]]) -> Vec<u32> {
    morton_sorted(points).into_iter().map(|(_, i)| i).collect()
}

/// `(Morton code, index)` of `points` on a 1024³ grid over their bounding box, sorted (so ties
/// go by index); see [`spatial_order`].
fn morton_sorted(points: &[[f64; 3]]) -> Vec<(u64, u32)> {
    let (lo, hi) = minmax::bounds(points);
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let k = [0, 1, 2].map(|a| if ext[a] > 0.0 { 1023.0 / ext[a] } else { 0.0 });
    // Spreads the low 10 bits of `v` to every third bit.
    let spread = |v: u64| {
        let mut x = v & 0x3ff;
        x = (x | (x << 16)) & 0x0300_00ff;
        x = (x | (x << 8)) & 0x0300_f00f;
        x = (x | (x << 4)) & 0x030c_30c3;
        (x | (x << 2)) & 0x0924_9249
    };
    let mut keyed: Vec<(u64, u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            // NaN and out-of-range values saturate in `as`, so any input gives some cell.
            let c = [0, 1, 2].map(|a| ((p[a] - lo[a]) * k[a]) as u64);
            (spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2, i as u32)
        })
        .collect();
    keyed.sort_unstable();
    keyed
}

// ---------------------------------------------------------------------------------------------
// kd-tree
// ---------------------------------------------------------------------------------------------

#[derive(Debug, Clone)]
struct KdNode {
    /// Split coordinate (internal nodes).
    split: f64,
    /// Split axis, or `LEAF`.
    axis: u32,
    /// Internal: left child (the right one follows it). Leaf: first point (leaf order).
    a: u32,
    /// Leaf: one past the last point.
    b: u32,
}

const LEAF: u32 = 3;

/// A kd-tree over 3D points for nearest-neighbour queries.
#[derive(Debug, Clone)]
pub struct KdTree {
    nodes: Vec<KdNode>,
    /// Points in leaf order.
    points: Vec<[f64; 3]>,
    /// Index of each leaf-order point in the input.
    ids: Vec<u32>,
    /// Leaf-order position of each input point.
    rank: Vec<u32>,
    /// Bounding box of all points.
    lo: [f64; 3],
    hi: [f64; 3],
}

impl KdTree {
    /// Builds the tree (median split along the widest axis of each node's points).
    pub fn new(points: &[[f64; 3]]) -> KdTree {
        let mut ids: Vec<u32> = (0..points.len() as u32).collect();
        let mut nodes: Vec<KdNode> = Vec::with_capacity(2 * points.len() / KD_LEAF + 1);
        let leaf = |s: usize, e: usize| KdNode { split: 0.0, axis: LEAF, a: s as u32, b: e as u32 };
        if !points.is_empty() {
            nodes.push(leaf(0, points.len()));
        }
        let mut stack: Vec<(usize, usize, usize)> = Vec::new();
        if !points.is_empty() {
            stack.push((0, 0, points.len()));
        }
        while let Some((ni, s, e)) = stack.pop() {
            if e - s <= KD_LEAF {
                continue;
            }
            let mut lo = [f64::INFINITY; 3];
            let mut hi = [f64::NEG_INFINITY; 3];
            for &i in &ids[s..e] {
                let p = points[i as usize];
                for k in 0..3 {
                    lo[k] = minmax::min(lo[k], p[k]);
                    hi[k] = minmax::max(hi[k], p[k]);
                }
            }
            let axis = widest([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]]);
            let mid = (e - s) / 2;
            ids[s..e].select_nth_unstable_by(mid, |&a, &b| {
                points[a as usize][axis].total_cmp(&points[b as usize][axis]).then(a.cmp(&b))
            });
            let left = nodes.len();
            nodes[ni] = KdNode { split: points[ids[s + mid] as usize][axis], axis: axis as u32, a: left as u32, b: 0 };
            // Left holds coordinates <= split, right >= split (equal values may sit on both
            // sides, which the pruning below allows for).
            nodes.push(leaf(s, s + mid));
            nodes.push(leaf(s + mid, e));
            stack.push((left + 1, s + mid, e));
            stack.push((left, s, s + mid));
        }
        let pts = ids.iter().map(|&i| points[i as usize]).collect();
        let mut rank = vec![0u32; ids.len()];
        for (r, &i) in ids.iter().enumerate() {
            rank[i as usize] = r as u32;
        }
        let (lo, hi) = minmax::bounds(points);
        KdTree { nodes, points: pts, ids, rank, lo, hi }
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// The point with input index `i`.
    pub fn point(&self, i: usize) -> [f64; 3] {
        self.points[self.rank[i] as usize]
    }

    /// True when the tree holds no point.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The nearest point to `q`: `(index, squared distance)`; among equally near points the
    /// smallest index. `None` for an empty tree.
    pub fn nearest(&self, q: [f64; 3]) -> Option<(usize, f64)> {
        self.nearest_within(q, f64::INFINITY)
    }

    /// Like [`KdTree::nearest`], starting from the point with input index `hint` (e.g. the
    /// answer for a nearby query): its distance bounds the search from the start, and the
    /// answer is the same as without the hint.
    pub fn nearest_hinted(&self, q: [f64; 3], hint: usize) -> Option<(usize, f64)> {
        match self.rank.get(hint) {
            // Seeded as the best so far (not only as a bound, which a cell's rounded lower
            // bound could exceed), so it is kept unless a point beats it.
            Some(&r) => self.nearest_from(q, dist2(self.points[r as usize], q), hint as u32),
            None => self.nearest(q),
        }
    }

    /// Like [`KdTree::nearest`], but only points with squared distance `<= max_d2` count.
    pub fn nearest_within(&self, q: [f64; 3], max_d2: f64) -> Option<(usize, f64)> {
        self.nearest_from(q, max_d2, u32::MAX)
    }

    /// The best of `(best_d2, best_id)` and the points that beat it (`u32::MAX`: none yet).
    fn nearest_from(&self, q: [f64; 3], mut best_d2: f64, mut best_id: u32) -> Option<(usize, f64)> {
        self.visit(q, best_d2, |d2, id| {
            if better(d2, id, best_d2, best_id) {
                best_d2 = d2;
                best_id = id;
            }
            best_d2
        });
        (best_id != u32::MAX).then_some((best_id as usize, best_d2))
    }

    /// The `k` nearest points to `q`, nearest first: `(index, squared distance)`, ties by index.
    pub fn k_nearest(&self, q: [f64; 3], k: usize) -> Vec<(usize, f64)> {
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(k + 1);
        if k == 0 {
            return Vec::new();
        }
        self.visit(q, f64::INFINITY, |d2, id| {
            if best.len() < k || better(d2, id, best[k - 1].0, best[k - 1].1) {
                // Insertion into a short sorted list: k is small in every use.
                let pos = best.iter().position(|&(bd, bi)| better(d2, id, bd, bi)).unwrap_or(best.len());
                best.insert(pos, (d2, id));
                best.truncate(k);
            }
            if best.len() == k {
                best[k - 1].0
            } else {
                f64::INFINITY
            }
        });
        best.into_iter().map(|(d, i)| (i as usize, d)).collect()
    }

    /// Depth-first traversal, nearer side first, pruning from `bound` on. `offer(d2, id)` sees
    /// every point that may still matter and returns the current pruning bound; a subtree is skipped only when its
    /// lower bound is strictly above it, so ties are always seen.
    fn visit(&self, q: [f64; 3], mut bound: f64, mut offer: impl FnMut(f64, u32) -> f64) {
        if self.nodes.is_empty() {
            return;
        }
        // (node, lower bound of the squared distance to its cell, per-axis offsets to the cell):
        // the incremental distance of Arya & Mount, exact for the cell the split planes bound.
        // Start from the offsets to the bounding box of all points, so outer cells are bounded.
        let mut off0 = [0.0; 3];
        for k in 0..3 {
            off0[k] = if q[k] < self.lo[k] {
                q[k] - self.lo[k]
            } else if q[k] > self.hi[k] {
                q[k] - self.hi[k]
            } else {
                0.0
            };
        }
        let lb0 = off0[0] * off0[0] + off0[1] * off0[1] + off0[2] * off0[2];
        let mut stack = [(0u32, 0.0f64, [0.0f64; 3]); STACK];
        stack[0] = (0, lb0, off0);
        let mut sp = 1usize;
        while sp > 0 {
            sp -= 1;
            let (ni, lb, off) = stack[sp];
            if lb > bound {
                continue;
            }
            let n = &self.nodes[ni as usize];
            if n.axis == LEAF {
                for j in n.a as usize..n.b as usize {
                    let d2 = dist2(self.points[j], q);
                    if d2 <= bound {
                        bound = offer(d2, self.ids[j]);
                    }
                }
                continue;
            }
            let ax = n.axis as usize;
            let diff = q[ax] - n.split;
            let (near, far) = if diff <= 0.0 { (n.a, n.a + 1) } else { (n.a + 1, n.a) };
            let mut far_off = off;
            // The far cell starts at the split plane; if the query is already outside the
            // box on that side, the box face stays the nearer bound.
            let d = if diff.abs() > off[ax].abs() { diff } else { off[ax] };
            far_off[ax] = d;
            let far_lb = lb - off[ax] * off[ax] + d * d;
            stack[sp] = (far, far_lb, far_off);
            stack[sp + 1] = (near, lb, off);
            sp += 2;
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Triangle BVH
// ---------------------------------------------------------------------------------------------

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

/// Where the line `o + t·d` meets the triangle `abc`: its parameter `t`, or `None` when the line
/// misses it or runs within about 1e-12 rad of its plane. Möller–Trumbore without back-face
/// culling, with a relative slack of 1e-9 on the barycentric coordinates so that a line through
/// a shared edge or vertex hits at least one of the triangles there. This is the exact test
/// [`TriangleBvh::line_nearest`] applies.
pub fn line_triangle(o: [f64; 3], d: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<f64> {
    line_triangle_n(o, d, dot(d, d).sqrt(), a, b, c)
}

fn line_triangle_n(o: [f64; 3], d: [f64; 3], dlen: f64, a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Option<f64> {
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

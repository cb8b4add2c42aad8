//! A kd-tree over points: nearest, nearest within a bound, nearest from a hint, and k nearest.
//! Built and searched iteratively (median split along the widest axis, depth-first search nearer
//! side first, pruned by the incremental cell distance of Arya & Mount).

use super::query::{better, STACK};
use crate::numeric::minmax;

/// Points per kd-tree leaf: small enough to prune well, large enough to keep the tree shallow.
const KD_LEAF: usize = 8;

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

//! What every spatial query shares: its tie-break (squared distance, then the smaller index, so
//! results never depend on traversal order) and the size of its traversal stack.

/// Traversal stack size. The kd-tree is balanced (depth ≤ log2 n) and the BVH's depth is at most
/// 30 (the Morton code's bits) + log2 n; a depth-first traversal holds at most depth + 1 entries.
pub(super) const STACK: usize = 128;

/// Compares `(d2, id)` pairs lexicographically: the fixed tie-break of every query.
pub(super) fn better(d2: f64, id: u32, best_d2: f64, best_id: u32) -> bool {
    d2 < best_d2 || (d2 == best_d2 && id < best_id)
}

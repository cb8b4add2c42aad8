//! Grouping by a small integer key in linear time (a stable counting sort): the faces of a mesh
//! by their first vertex when welding, the vertices of a mesh by their patch when partitioning.

/// Writes `items` into `out` grouped by `key` (each below `buckets`), keeping their order
/// within a group, and returns where each group starts: group `b` is
/// `out[starts[b]..starts[b + 1]]`. `out` is cleared first, so one buffer serves many calls.
///
/// Panics if a key is not below `buckets`.
pub fn group_by_key<T: Copy + Default>(
    items: &[T],
    buckets: usize,
    key: impl Fn(&T) -> usize,
    out: &mut Vec<T>,
) -> Vec<usize> {
    let mut starts = vec![0usize; buckets + 1];
    for item in items {
        starts[key(item) + 1] += 1;
    }
    for b in 0..buckets {
        starts[b + 1] += starts[b];
    }
    let mut next = starts.clone();
    out.clear();
    out.resize(items.len(), T::default());
    for item in items {
        let slot = &mut next[key(item)];
        out[*slot] = *item;
        *slot += 1;
    }
    starts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn groups_keep_their_order_and_cover_every_item() {
        let items: Vec<u32> = (0..50).map(|i| (i * 37) % 50).collect();
        let mut out = vec![99; 3];
        let starts = group_by_key(&items, 7, |&x| (x % 7) as usize, &mut out);
        assert_eq!(starts.len(), 8);
        assert_eq!(starts[7], items.len());
        for b in 0..7 {
            let group = &out[starts[b]..starts[b + 1]];
            let expected: Vec<u32> = items.iter().copied().filter(|&x| x % 7 == b as u32).collect();
            assert_eq!(group, expected.as_slice(), "group {b}");
        }
        assert_eq!(group_by_key(&[] as &[u32], 3, |&x| x as usize, &mut out), vec![0; 4]);
        assert!(out.is_empty());
    }
}

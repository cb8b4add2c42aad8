//! Colour refinement (Weisfeiler–Lehman) of the vertex graph: colours that depend on the graph's
//! structure alone, and the structural rank of every vertex they give, the partition's only
//! tie-break. A round hashes each vertex's colour with its neighbours' colours, sorted by a fixed
//! comparator network for the common row lengths.

use crate::mesh::Adjacency;

const REFINEMENT_ROUNDS: usize = 48;

fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A rank for every vertex from its structure alone: colour refinement, where a vertex's colour
/// is repeatedly replaced by a hash of itself and its neighbours' sorted colours, starting from
/// degrees. Rank = position in colour order; vertices no refinement separates (true symmetries)
/// fall back to their welded number.
pub fn structural_rank(adj: &Adjacency) -> Vec<u32> {
    ranks(&refined_colours(adj), None)
}

/// The colours colour refinement settles on: a function of the graph's structure alone, so
/// any numbering of one graph gives each vertex the same colour.
pub(super) fn refined_colours(adj: &Adjacency) -> Vec<u64> {
    let n = adj.len();
    let mut colour: Vec<u64> = (0..n).map(|v| mix(adj.row(v).len() as u64)).collect();
    let mut next: Vec<u64> = Vec::with_capacity(n);
    let mut distinct = 0usize;
    let mut scratch: Vec<u64> = Vec::new();
    let mut table: Vec<u64> = Vec::new();
    for _ in 0..REFINEMENT_ROUNDS {
        refine_round(adj, &colour, &mut next, &mut scratch);
        std::mem::swap(&mut colour, &mut next);
        let classes = count_distinct(&colour, &mut table);
        if classes == n || classes == distinct {
            break;
        }
        distinct = classes;
    }
    colour
}

/// One round of colour refinement: `next[v]` hashes `colour[v]` with its neighbours' colours,
/// sorted. A function of its own, called once per round, because V8 runs a wasm call to its end
/// in the code it started in: inlined into the loop over rounds, a million-vertex mesh ran all of
/// its rounds in the baseline compiler's code on a cold start, at twice the time.
#[inline(never)]
fn refine_round(adj: &Adjacency, colour: &[u64], next: &mut Vec<u64>, scratch: &mut Vec<u64>) {
    next.clear();
    next.extend((0..adj.len()).map(|v| {
        let row = adj.row(v);
        let start = mix(colour[v] ^ 0xA5A5_A5A5);
        // Rows of a fixed length need no padding hashed around and no loop, and almost every
        // vertex of a mesh has five to seven neighbours. Up to six take the 12-exchange
        // network, where eight values take 19.
        match row.len() {
            6 => hash_fixed::<6, 6>(start, row, colour, sort6),
            5 => hash_fixed::<5, 6>(start, row, colour, sort6),
            7 => hash_fixed::<7, 8>(start, row, colour, sort8),
            4 => hash_fixed::<4, 6>(start, row, colour, sort6),
            8 => hash_fixed::<8, 8>(start, row, colour, sort8),
            0..=3 => hash_fixed::<3, 6>(start, row, colour, sort6),
            _ => {
                scratch.clear();
                scratch.extend(row.iter().map(|&u| colour[u as usize]));
                scratch.sort_unstable();
                scratch.iter().fold(start, |acc, &x| mix(acc ^ x))
            }
        }
    }));
}

/// `start` hashed with the colours of `row`, sorted by `sort`. A row of exactly `N` takes an
/// unrolled path; shorter ones a loop. The slots past the row are padded with `u64::MAX`, which
/// sorts last and is never hashed.
#[inline(always)]
fn hash_fixed<const N: usize, const M: usize>(start: u64, row: &[u32], colour: &[u64], sort: fn(&mut [u64; M])) -> u64 {
    let mut c = [u64::MAX; M];
    if let Ok(row) = <&[u32; N]>::try_from(row) {
        for (x, &u) in c.iter_mut().zip(row) {
            *x = colour[u as usize];
        }
        sort(&mut c);
        return c[..N].iter().fold(start, |acc, &x| mix(acc ^ x));
    }
    for (x, &u) in c.iter_mut().zip(row) {
        *x = colour[u as usize];
    }
    sort(&mut c);
    c[..row.len().min(M)].iter().fold(start, |acc, &x| mix(acc ^ x))
}

/// Rank = position in (colour, vertex number) order, the number `number[v]` where given, else `v`.
pub(super) fn ranks(colour: &[u64], number: Option<&[u32]>) -> Vec<u32> {
    let n = colour.len();
    // (colour, number) pairs are distinct (numbers are a permutation), so an unstable sort gives
    // the one order.
    let mut order: Vec<(u64, u32, u32)> =
        colour.iter().zip(0..n as u32).map(|(&c, v)| (c, number.map_or(v, |m| m[v as usize]), v)).collect();
    order.sort_unstable();
    let mut rank = vec![0u32; n];
    for (r, &(_, _, v)) in order.iter().enumerate() {
        rank[v as usize] = r as u32;
    }
    rank
}

/// Sorts six values with a fixed network of 12 compare-exchanges in five layers (see [`sort8`]).
fn sort6(c: &mut [u64; 6]) {
    let [mut a, mut b, mut c2, mut d, mut e, mut f] = *c;
    let cx = |x: &mut u64, y: &mut u64| (*x, *y) = ((*x).min(*y), (*x).max(*y));
    cx(&mut a, &mut f);
    cx(&mut b, &mut d);
    cx(&mut c2, &mut e);
    cx(&mut b, &mut c2);
    cx(&mut d, &mut e);
    cx(&mut a, &mut d);
    cx(&mut c2, &mut f);
    cx(&mut a, &mut b);
    cx(&mut c2, &mut d);
    cx(&mut e, &mut f);
    cx(&mut b, &mut c2);
    cx(&mut d, &mut e);
    *c = [a, b, c2, d, e, f];
}

/// Sorts eight values with a fixed network of 19 compare-exchanges: no data-dependent branches,
/// where sorting a vertex's few neighbour colours was mostly mispredicted branches.
fn sort8(c: &mut [u64; 8]) {
    // Written out (not a loop over a table) so that the eight values stay in registers.
    let [mut a, mut b, mut c2, mut d, mut e, mut f, mut g, mut h] = *c;
    let cx = |x: &mut u64, y: &mut u64| (*x, *y) = ((*x).min(*y), (*x).max(*y));
    cx(&mut a, &mut c2);
    cx(&mut b, &mut d);
    cx(&mut e, &mut g);
    cx(&mut f, &mut h);
    cx(&mut a, &mut e);
    cx(&mut b, &mut f);
    cx(&mut c2, &mut g);
    cx(&mut d, &mut h);
    cx(&mut a, &mut b);
    cx(&mut c2, &mut d);
    cx(&mut e, &mut f);
    cx(&mut g, &mut h);
    cx(&mut c2, &mut e);
    cx(&mut d, &mut f);
    cx(&mut b, &mut e);
    cx(&mut d, &mut g);
    cx(&mut b, &mut c2);
    cx(&mut d, &mut e);
    cx(&mut f, &mut g);
    *c = [a, b, c2, d, e, f, g, h];
}

/// Number of distinct values in `values`, by open addressing in `table` (scratch): one pass, where
/// a sort per refinement round cost more than the round itself. The colours are hashes already,
/// so their low bits index the table directly. Out of line, as it is called once per round
/// (see [`refine_round`]).
#[inline(never)]
fn count_distinct(values: &[u64], table: &mut Vec<u64>) -> usize {
    const EMPTY: u64 = u64::MAX;
    let size = (values.len() + values.len() / 2).next_power_of_two().max(16);
    table.clear();
    table.resize(size, EMPTY);
    let mask = size - 1;
    let mut count = 0;
    let mut has_empty_value = false;
    for &v in values {
        if v == EMPTY {
            count += usize::from(!has_empty_value);
            has_empty_value = true;
            continue;
        }
        let mut i = (v as usize) & mask;
        loop {
            if table[i] == EMPTY {
                table[i] = v;
                count += 1;
                break;
            }
            if table[i] == v {
                break;
            }
            i = (i + 1) & mask;
        }
    }
    count
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_networks_sort_every_zero_one_input() {
        // A comparator network sorts every input when it sorts every input of zeros and ones.
        for bits in 0u32..256 {
            let mut c: [u64; 8] = std::array::from_fn(|i| u64::from(bits >> i & 1));
            let mut sorted = c;
            sorted.sort_unstable();
            sort8(&mut c);
            assert_eq!(c, sorted, "input {bits:08b}");
        }
        for bits in 0u32..64 {
            let mut c: [u64; 6] = std::array::from_fn(|i| u64::from(bits >> i & 1));
            let mut sorted = c;
            sorted.sort_unstable();
            sort6(&mut c);
            assert_eq!(c, sorted, "input {bits:06b}");
        }
    }

    #[test]
    fn every_row_length_hashes_as_the_sorted_fold() {
        // Rows of 3 to 12 neighbours (and colours that include the padding value) against the
        // plain definition: sort the neighbours' colours, fold them into the vertex's own.
        let adj = crate::io::fixtures::fixture("stanford-bunny.obj").adjacency();
        let lengths: std::collections::BTreeSet<usize> = (0..adj.len()).map(|v| adj.row(v).len()).collect();
        assert!((3..=9).all(|l| lengths.contains(&l)), "{lengths:?}");
        let colour: Vec<u64> =
            (0..adj.len() as u64).map(|v| if v % 97 == 0 { u64::MAX } else { mix(v % 5000) }).collect();
        let mut next = Vec::new();
        refine_round(&adj, &colour, &mut next, &mut Vec::new());
        for v in 0..adj.len() {
            let mut c: Vec<u64> = adj.row(v).iter().map(|&u| colour[u as usize]).collect();
            c.sort_unstable();
            let expected = c.iter().fold(mix(colour[v] ^ 0xA5A5_A5A5), |acc, &x| mix(acc ^ x));
            assert_eq!(next[v], expected, "vertex {v} of {} neighbours", c.len());
        }
    }

    #[test]
    fn distinct_values_are_counted() {
        let mut table = Vec::new();
        assert_eq!(count_distinct(&[], &mut table), 0);
        assert_eq!(count_distinct(&[5, 5, u64::MAX, 7, u64::MAX, 5 + 32], &mut table), 4);
        let many: Vec<u64> = (0..1000u64).map(|i| (i % 37) * 64).collect();
        assert_eq!(count_distinct(&many, &mut table), 37);
    }
}

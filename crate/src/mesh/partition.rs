//! Partition of a welded mesh into connected, balanced patches of about a target size, decided
//! from connectivity alone: vertices are ranked by colour refinement (Weisfeiler–Lehman) of the
//! vertex graph, and seeds, growth and ties use hop distances and those ranks. So a renumbered
//! copy, or one whose positions were moved (marked, noisy, smoothed, quantized, rotated), gets
//! exactly the same patches.
//!
//! Hop distances are small integers and ranks are a permutation, so every priority queue here is
//! a list per distance level whose members are taken in rank order: the same order a heap keyed
//! by (distance, rank) would give, at a fraction of its cost.

use crate::mesh::Adjacency;
use std::cmp::Reverse;

/// Patches of a mesh.
#[derive(Debug, Clone, PartialEq)]
pub struct Partition {
    /// Patch of each vertex.
    pub labels: Vec<u32>,
    /// Vertices of each patch, ascending.
    pub patches: Vec<Vec<u32>>,
}

const LLOYD_ROUNDS: usize = 6;
const REFINEMENT_ROUNDS: usize = 48;

/// Splits the mesh into connected patches of about `target` vertices: each connected component
/// gets `max(1, round(n / target))` patches.
pub fn partition(adj: &Adjacency, target: usize) -> Partition {
    let n = adj.len();
    let target = target.max(1);
    // Everything below runs on a breadth-first renumbering, where a vertex's neighbours sit
    // near it in memory: on a mesh whose numbering scatters neighbours (a subdivided one numbers
    // edge midpoints after the old vertices) the passes were bound by cache misses. Every
    // decision is by hop distance and rank, never by number, so the patches are the same.
    let (old_of, local) = breadth_first(adj);
    let rank_of_old = ranks(&to_old_numbers(&old_of, &refined_colours(&local)));
    let rank: Vec<u32> = old_of.iter().map(|&old| rank_of_old[old as usize]).collect();
    let mut comps = crate::mesh::partition::components(&local);
    // Components in an order fixed by structure: larger first, then by their best-ranked vertex.
    comps.sort_by_key(|c| (Reverse(c.len()), c.iter().map(|&v| rank[v as usize]).min()));
    let mut labels = vec![u32::MAX; n];
    let mut scratch = Scratch::new(&local, &rank);
    let mut groups = Vec::with_capacity(comps.len());
    let mut next_label = 0u32;
    for comp in &comps {
        let k = ((comp.len() as f64 / target as f64).round() as usize).clamp(1, comp.len());
        let seeds = farthest_point_seeds(&local, comp, k, &rank, &mut scratch);
        grow(&local, comp, &seeds, &mut labels, next_label, &mut scratch);
        groups.push((next_label, seeds));
        next_label += k as u32;
    }
    // The Lloyd rounds run on a second renumbering, patch by patch: growing takes one vertex
    // from each patch in turn, and in breadth-first order a patch's frontier is spread over the
    // whole of memory, so on a large mesh nearly every vertex it touched was a cache miss.
    let seeds: Vec<u32> = groups.iter().flat_map(|(_, s)| s.iter().copied()).collect();
    let (local_of, new_of, graph) = patch_major(&local, &labels, &seeds);
    drop(local);
    let rank: Vec<u32> = local_of.iter().map(|&v| rank[v as usize]).collect();
    let mut labels: Vec<u32> = local_of.iter().map(|&v| labels[v as usize]).collect();
    let mut scratch = Scratch::new(&graph, &rank);
    // Each component's patches are consecutive labels, so its vertices are one run.
    let mut start = 0usize;
    for ((base, seeds), comp) in groups.iter().zip(&comps) {
        let members: Vec<u32> = (start as u32..(start + comp.len()) as u32).collect();
        start += comp.len();
        let mut seeds: Vec<u32> = seeds.iter().map(|&s| new_of[s as usize]).collect();
        for _ in 0..LLOYD_ROUNDS {
            let moved = centres(&graph, &members, &seeds, &rank, &labels, *base, &mut scratch);
            if moved == seeds {
                break;
            }
            seeds = moved;
            grow(&graph, &members, &seeds, &mut labels, *base, &mut scratch);
        }
    }
    let old_of: Vec<u32> = local_of.iter().map(|&v| old_of[v as usize]).collect();
    let labels = to_old_numbers(&old_of, &labels);
    let mut patches = vec![Vec::new(); next_label as usize];
    for (v, &l) in labels.iter().enumerate() {
        patches[l as usize].push(v as u32);
    }
    Partition { labels, patches }
}

/// Per-vertex `values` of the renumbered graph, indexed by the original numbers instead.
fn to_old_numbers<T: Copy + Default>(old_of: &[u32], values: &[T]) -> Vec<T> {
    let mut out = vec![T::default(); values.len()];
    for (&old, &v) in old_of.iter().zip(values) {
        out[old as usize] = v;
    }
    out
}

/// A breadth-first numbering of the graph (components in order of their smallest vertex) as
/// `old_of[new]`, and the graph renumbered by it, rows sorted.
fn breadth_first(adj: &Adjacency) -> (Vec<u32>, Adjacency) {
    let n = adj.len();
    let mut new_of = vec![u32::MAX; n];
    let mut old_of: Vec<u32> = Vec::with_capacity(n);
    for s in 0..n {
        if new_of[s] != u32::MAX {
            continue;
        }
        new_of[s] = old_of.len() as u32;
        old_of.push(s as u32);
        let mut head = old_of.len() - 1;
        while head < old_of.len() {
            let v = old_of[head] as usize;
            head += 1;
            for &u in adj.row(v) {
                if new_of[u as usize] == u32::MAX {
                    new_of[u as usize] = old_of.len() as u32;
                    old_of.push(u);
                }
            }
        }
    }
    let graph = renumbered(adj, &old_of, &new_of);
    (old_of, graph)
}

/// A numbering patch by patch, in label order, each patch breadth-first from its seed (`seeds`
/// indexed by label), as `old_of[new]` and its inverse `new_of[old]`, and the graph renumbered
/// by it. Patches are connected, so each search reaches its whole patch.
fn patch_major(adj: &Adjacency, labels: &[u32], seeds: &[u32]) -> (Vec<u32>, Vec<u32>, Adjacency) {
    let n = adj.len();
    let mut new_of = vec![u32::MAX; n];
    let mut old_of: Vec<u32> = Vec::with_capacity(n);
    for (label, &s) in seeds.iter().enumerate() {
        let mut head = old_of.len();
        new_of[s as usize] = old_of.len() as u32;
        old_of.push(s);
        while head < old_of.len() {
            let v = old_of[head] as usize;
            head += 1;
            for &u in adj.row(v) {
                if new_of[u as usize] == u32::MAX && labels[u as usize] == label as u32 {
                    new_of[u as usize] = old_of.len() as u32;
                    old_of.push(u);
                }
            }
        }
    }
    // Growing keeps patches connected, so nothing is left; were a patch ever split, its other
    // pieces would still get numbers, and the numbering stays a permutation.
    for (v, new) in new_of.iter_mut().enumerate() {
        if *new == u32::MAX {
            *new = old_of.len() as u32;
            old_of.push(v as u32);
        }
    }
    let graph = renumbered(adj, &old_of, &new_of);
    (old_of, new_of, graph)
}

/// `adj` with vertex `old_of[new]` numbered `new` (`new_of` is the inverse), rows sorted.
fn renumbered(adj: &Adjacency, old_of: &[u32], new_of: &[u32]) -> Adjacency {
    let mut offsets = Vec::with_capacity(old_of.len() + 1);
    let mut neighbors = Vec::with_capacity(adj.neighbors.len());
    offsets.push(0);
    for &old in old_of {
        let from = neighbors.len();
        neighbors.extend(adj.row(old as usize).iter().map(|&u| new_of[u as usize]));
        neighbors[from..].sort_unstable();
        offsets.push(neighbors.len());
    }
    Adjacency { offsets, neighbors }
}

/// Buffers shared by the steps of one partition, so the Lloyd rounds allocate nothing per patch.
struct Scratch {
    /// Hop distances (per vertex).
    dist: Vec<u32>,
    /// Per vertex, what growing looks up about it, side by side in memory: growth visits the
    /// vertices of many patches in turn, so it is bound by cache misses.
    cells: Vec<Cell>,
    /// Breadth-first queue: only appended to (a search reaches each vertex once), and read
    /// from a moving head.
    queue: Vec<u32>,
    /// The vertices of each patch, patch after patch.
    members: Vec<u32>,
    /// Each growing patch's frontier as `rank << 32 | vertex`: those at its current hop level,
    /// best last, and those at the next level, unordered.
    frontiers: Vec<(Vec<u64>, Vec<u64>)>,
}

/// A vertex while growing.
#[derive(Clone, Copy)]
struct Cell {
    /// Its patch label, or `u32::MAX`.
    label: u32,
    /// The last patch that queued it (`u32::MAX`: none).
    queued: u32,
    /// Its structural rank.
    rank: u32,
    /// Where its row of the adjacency starts (the next cell's start ends it), kept here so
    /// that claiming a vertex reads one line less.
    start: usize,
}

impl Scratch {
    /// Buffers for a graph `adj` whose vertices have ranks `rank`.
    fn new(adj: &Adjacency, rank: &[u32]) -> Scratch {
        let cell = |v: usize, rank: u32| Cell { label: u32::MAX, queued: u32::MAX, rank, start: adj.offsets[v] };
        let mut cells: Vec<Cell> = rank.iter().enumerate().map(|(v, &r)| cell(v, r)).collect();
        // A last cell that only ends the last row.
        cells.push(cell(rank.len(), u32::MAX));
        Scratch {
            dist: vec![u32::MAX; rank.len()],
            cells,
            queue: Vec::new(),
            members: Vec::new(),
            frontiers: Vec::new(),
        }
    }
}

/// A queue entry ordered by rank that carries its vertex.
fn entry(rank: u32, v: u32) -> u64 {
    u64::from(rank) << 32 | u64::from(v)
}

/// Connected components, each sorted, in order of their smallest vertex.
pub fn components(adj: &Adjacency) -> Vec<Vec<u32>> {
    let n = adj.len();
    let mut seen = vec![false; n];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for s in 0..n {
        if seen[s] {
            continue;
        }
        seen[s] = true;
        stack.push(s as u32);
        let mut comp = Vec::new();
        while let Some(v) = stack.pop() {
            comp.push(v);
            for &u in adj.row(v as usize) {
                if !seen[u as usize] {
                    seen[u as usize] = true;
                    stack.push(u);
                }
            }
        }
        comp.sort_unstable();
        out.push(comp);
    }
    out
}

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
    ranks(&refined_colours(adj))
}

/// The colours colour refinement settles on: a function of the graph's structure alone, so
/// any numbering of one graph gives each vertex the same colour.
fn refined_colours(adj: &Adjacency) -> Vec<u64> {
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

/// Rank = position in (colour, vertex number) order.
fn ranks(colour: &[u64]) -> Vec<u32> {
    let n = colour.len();
    // (colour, vertex) pairs are distinct, so an unstable sort gives the one order.
    let mut order: Vec<(u64, u32)> = colour.iter().zip(0..n as u32).map(|(&c, v)| (c, v)).collect();
    order.sort_unstable();
    let mut rank = vec![0u32; n];
    for (r, &(_, v)) in order.iter().enumerate() {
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

/// Breadth-first hop distances from `source` over its component (`dist` is scratch, set to
/// `u32::MAX` on entry for those vertices).
fn bfs(adj: &Adjacency, source: u32, dist: &mut [u32], q: &mut Vec<u32>) {
    q.clear();
    dist[source as usize] = 0;
    q.push(source);
    let mut head = 0;
    while let Some(&v) = q.get(head) {
        head += 1;
        let d = dist[v as usize] + 1;
        for &u in adj.row(v as usize) {
            if dist[u as usize] == u32::MAX {
                dist[u as usize] = d;
                q.push(u);
            }
        }
    }
}

/// `k` seeds by farthest-point sampling in hop distance, ties to the best rank; the first seed
/// is the vertex farthest from the component's best-ranked vertex.
fn farthest_point_seeds(adj: &Adjacency, comp: &[u32], k: usize, rank: &[u32], scratch: &mut Scratch) -> Vec<u32> {
    let Scratch { dist, queue: q, .. } = scratch;
    let farthest =
        |dist: &[u32]| *comp.iter().max_by_key(|&&v| (dist[v as usize], Reverse(rank[v as usize]))).unwrap_or(&comp[0]);
    let start = *comp.iter().min_by_key(|&&v| rank[v as usize]).unwrap_or(&comp[0]);
    for &v in comp {
        dist[v as usize] = u32::MAX;
    }
    bfs(adj, start, dist, q);
    let first = farthest(dist);
    for &v in comp {
        dist[v as usize] = u32::MAX;
    }
    bfs(adj, first, dist, q);
    let mut seeds = vec![first];
    // `dist` now holds each vertex's hop distance to its nearest seed. The next seed is the
    // farthest vertex (ties to the best rank). Distances only shrink, and a new seed only brings
    // vertices nearer than the farthest level, so once a level is the farthest it gains no
    // members: take its current members in rank order, skipping those a seed taken meanwhile
    // brought nearer. A vertex is listed again at each distance it drops to; stale entries are
    // skipped the same way.
    let top = comp.iter().map(|&v| dist[v as usize]).max().unwrap_or(0) as usize;
    let mut levels: Vec<Vec<u64>> = vec![Vec::new(); top + 1];
    for &v in comp {
        levels[dist[v as usize] as usize].push(entry(rank[v as usize], v));
    }
    let mut level = top;
    while seeds.len() < k && level > 0 {
        let mut members = std::mem::take(&mut levels[level]);
        members.sort_unstable();
        for &e in &members {
            let s = e as u32;
            if dist[s as usize] as usize != level {
                continue;
            }
            seeds.push(s);
            if seeds.len() == k {
                break;
            }
            bring_nearer(adj, s, rank, dist, &mut levels, q);
        }
        level -= 1;
    }
    seeds
}

/// The incremental update after seed `s` is taken: only vertices that get nearer to it are
/// visited, and each is listed at its new level. Called once per seed (see [`refine_round`] for
/// why that matters in wasm).
#[inline(never)]
fn bring_nearer(adj: &Adjacency, s: u32, rank: &[u32], dist: &mut [u32], levels: &mut [Vec<u64>], q: &mut Vec<u32>) {
    dist[s as usize] = 0;
    q.clear();
    q.push(s);
    let mut head = 0;
    while let Some(&v) = q.get(head) {
        head += 1;
        let d = dist[v as usize] + 1;
        for &u in adj.row(v as usize) {
            if d < dist[u as usize] {
                dist[u as usize] = d;
                levels[d as usize].push(entry(rank[u as usize], u));
                q.push(u);
            }
        }
    }
}

/// Balanced region growing from `seeds`, labelling them `base + i`: the smallest patch claims
/// next, taking its frontier vertex nearest its seed in hops (ties to the best rank). Every
/// patch is connected because it only claims neighbours of its own vertices. Kept out of line,
/// as it is called once per Lloyd round (see [`refine_round`]).
#[inline(never)]
fn grow(adj: &Adjacency, comp: &[u32], seeds: &[u32], labels: &mut [u32], base: u32, scratch: &mut Scratch) {
    let Scratch { cells, frontiers, .. } = scratch;
    for &v in comp {
        cells[v as usize].label = u32::MAX;
        cells[v as usize].queued = u32::MAX;
    }
    let k = seeds.len();
    if frontiers.len() < k {
        frontiers.resize_with(k, Default::default);
    }
    for (i, &s) in seeds.iter().enumerate() {
        cells[s as usize].label = base + i as u32;
    }
    for (i, &s) in seeds.iter().enumerate() {
        let (now, later) = &mut frontiers[i];
        now.clear();
        later.clear();
        for &u in adj.row(s as usize) {
            let c = &mut cells[u as usize];
            if c.label == u32::MAX && c.queued != i as u32 {
                c.queued = i as u32;
                later.push(entry(c.rank, u));
            }
        }
    }
    // Patches all start with one vertex and grow by one per turn, so "the smallest patch, ties to
    // the lowest index" is a round robin over the patches that still have a frontier.
    let mut active: Vec<u32> = (0..k as u32).collect();
    let mut touched = 0u32;
    while !active.is_empty() {
        let mut kept = 0;
        for j in 0..active.len() {
            let i = active[j];
            // Claiming is bound by cache misses, one patch after another, with branches no
            // predictor gets right in between. Reading the next-but-one patch's likely claim
            // now has its lines on the way by its turn.
            if let Some(&ahead) = active.get(j + 2) {
                if let Some(&e) = frontiers[ahead as usize].0.last() {
                    let c = cells[e as u32 as usize];
                    touched ^= c.label ^ adj.neighbors.get(c.start).copied().unwrap_or(0);
                }
            }
            if claim(adj, cells, &mut frontiers[i as usize], i, base) {
                active[kept] = i;
                kept += 1;
            }
        }
        active.truncate(kept);
    }
    std::hint::black_box(touched);
    for &v in comp {
        labels[v as usize] = cells[v as usize].label;
    }
}

/// Patch `i`'s turn in [`grow`]: it claims its best frontier vertex, and queues that vertex's
/// unclaimed neighbours for its next level. False when its frontier is empty.
#[inline(always)]
fn claim(adj: &Adjacency, cells: &mut [Cell], frontier: &mut (Vec<u64>, Vec<u64>), i: u32, base: u32) -> bool {
    let (now, later) = frontier;
    // A patch claims in nondecreasing hops, so a vertex's first entry in its frontier is its
    // nearest; once that entry is taken the vertex is labelled, and any later entry would be
    // skipped. So a vertex is queued once per patch (`queued` remembers the last patch only,
    // and a repeated entry is harmless).
    loop {
        let Some(e) = now.pop() else {
            if later.is_empty() {
                return false;
            }
            std::mem::swap(now, later);
            now.sort_unstable_by(|a, b| b.cmp(a));
            continue;
        };
        let u = e as u32;
        if cells[u as usize].label != u32::MAX {
            continue;
        }
        cells[u as usize].label = base + i;
        let row = cells[u as usize].start..cells[u as usize + 1].start;
        for &w in &adj.neighbors[row] {
            let c = &mut cells[w as usize];
            if c.label == u32::MAX && c.queued != i {
                c.queued = i;
                later.push(entry(c.rank, w));
            }
        }
        return true;
    }
}

/// Lloyd step in hops for every patch of a component (labelled `base + i`): a patch's new seed
/// is its vertex farthest from the patch's border (ties to the best rank), or the old seed when
/// the patch has no border. Each patch's distances come from a breadth-first search of its own
/// from its border vertices, which never leaves it: one search over all patches at once gives
/// the same distances, but visits the whole mesh once per hop level, which on a big mesh made
/// nearly every visit a cache miss. Out of line like [`grow`].
#[inline(never)]
fn centres(
    adj: &Adjacency,
    comp: &[u32],
    seeds: &[u32],
    rank: &[u32],
    labels: &[u32],
    base: u32,
    scratch: &mut Scratch,
) -> Vec<u32> {
    let Scratch { dist, queue, members, .. } = scratch;
    let k = seeds.len();
    let starts = crate::numeric::buckets::group_by_key(comp, k, |&v| (labels[v as usize] - base) as usize, members);
    let mut out = Vec::with_capacity(k);
    for (patch, &seed) in members_of(members, &starts).zip(seeds) {
        queue.clear();
        for &v in patch {
            let own = labels[v as usize];
            if adj.row(v as usize).iter().any(|&u| labels[u as usize] != own) {
                dist[v as usize] = 0;
                queue.push(v);
            } else {
                dist[v as usize] = u32::MAX;
            }
        }
        let mut head = 0;
        while let Some(&v) = queue.get(head) {
            head += 1;
            let (own, d) = (labels[v as usize], dist[v as usize] + 1);
            for &u in adj.row(v as usize) {
                if dist[u as usize] == u32::MAX && labels[u as usize] == own {
                    dist[u as usize] = d;
                    queue.push(u);
                }
            }
        }
        let best = patch
            .iter()
            .filter(|&&v| dist[v as usize] != u32::MAX)
            .max_by_key(|&&v| (dist[v as usize], Reverse(rank[v as usize]), v));
        out.push(best.map_or(seed, |&v| v));
    }
    out
}

/// The runs of `members` that `starts` (one more than the runs) bounds.
fn members_of<'a>(members: &'a [u32], starts: &'a [usize]) -> impl Iterator<Item = &'a [u32]> + 'a {
    starts.windows(2).map(|w| &members[w[0]..w[1]])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{fixture, RawMesh, WeldedMesh};

    /// A `w × h` grid of squares split into triangles, with a little relief.
    fn grid(w: usize, h: usize) -> RawMesh {
        let mut positions = Vec::new();
        for j in 0..=h {
            for i in 0..=w {
                let (x, y) = (i as f64, j as f64);
                positions.push([x, y, 0.05 * (x * 0.7).sin() * (y * 0.3).cos()]);
            }
        }
        let id = |i: usize, j: usize| (j * (w + 1) + i) as u32;
        let mut triangles = Vec::new();
        for j in 0..h {
            for i in 0..w {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        RawMesh { positions, triangles }
    }

    fn assert_connected(adj: &Adjacency, patch: &[u32]) {
        let set: std::collections::HashSet<u32> = patch.iter().copied().collect();
        let mut seen = std::collections::HashSet::from([patch[0]]);
        let mut stack = vec![patch[0]];
        while let Some(v) = stack.pop() {
            for &u in adj.row(v as usize) {
                if set.contains(&u) && seen.insert(u) {
                    stack.push(u);
                }
            }
        }
        assert_eq!(seen.len(), patch.len(), "patch is not connected");
    }

    #[test]
    fn patches_are_connected_balanced_and_cover_everything() {
        for m in [WeldedMesh::weld(&grid(60, 40)).unwrap(), fixture("cow.obj"), fixture("fandisk.obj")] {
            let adj = m.adjacency();
            let p = partition(&adj, 500);
            assert_eq!(p.patches.len(), ((m.vertex_count() as f64) / 500.0).round() as usize);
            assert_eq!(p.patches.iter().map(|x| x.len()).sum::<usize>(), m.vertex_count());
            let mean = m.vertex_count() as f64 / p.patches.len() as f64;
            for patch in &p.patches {
                assert_connected(&adj, patch);
                assert!(
                    (patch.len() as f64) > 0.5 * mean && (patch.len() as f64) < 1.5 * mean,
                    "unbalanced: {} vs mean {mean}",
                    patch.len()
                );
            }
        }
    }

    #[test]
    fn renumbering_and_moving_vertices_give_the_same_patches() {
        let path = format!("{}/../tests/fixtures/meshes/cow.obj", env!("CARGO_MANIFEST_DIR"));
        let raw = crate::io::read("cow.obj", &std::fs::read(path).unwrap()).unwrap().mesh().clone();
        let n = raw.positions.len();
        // A fixed scramble of vertex numbers, and a rotation plus wobble that reorders the welded
        // (position-sorted) numbering completely.
        let perm: Vec<u32> = (0..n as u32).map(|i| ((i as u64 * 7919 + 13) % n as u64) as u32).collect();
        let mut positions = vec![[0.0; 3]; n];
        for (old, &new) in perm.iter().enumerate() {
            let p = raw.positions[old];
            positions[new as usize] = [p[1] * 0.9 + 0.001 * (old as f64).sin(), -p[0], p[2] + 3.0];
        }
        let triangles = raw.triangles.iter().map(|t| t.map(|i| perm[i as usize])).collect();
        let a = WeldedMesh::weld(&raw).unwrap();
        let b = WeldedMesh::weld(&RawMesh { positions, triangles }).unwrap();
        let pa = partition(&a.adjacency(), 500);
        let pb = partition(&b.adjacency(), 500);
        let mut a_to_b = vec![0u32; a.vertex_count()];
        for old in 0..n {
            if a.raw_to_welded[old] != crate::mesh::UNREFERENCED {
                a_to_b[a.raw_to_welded[old] as usize] = b.raw_to_welded[perm[old] as usize];
            }
        }
        for (v, &w) in a_to_b.iter().enumerate() {
            assert_eq!(pa.labels[v], pb.labels[w as usize], "vertex {v} changed patch");
        }
    }

    #[test]
    fn patch_major_numbers_each_patch_as_one_run() {
        let m = fixture("cow.obj");
        let adj = m.adjacency();
        let p = partition(&adj, 500);
        let seeds: Vec<u32> = p.patches.iter().map(|patch| patch[patch.len() / 2]).collect();
        let (old_of, new_of, graph) = patch_major(&adj, &p.labels, &seeds);
        let mut start = 0;
        for (label, patch) in p.patches.iter().enumerate() {
            let run = &old_of[start..start + patch.len()];
            assert!(run.iter().all(|&v| p.labels[v as usize] == label as u32), "patch {label} is not one run");
            assert_eq!(run[0], seeds[label], "a run starts at its seed");
            start += patch.len();
        }
        for (new, &old) in old_of.iter().enumerate() {
            assert_eq!(new_of[old as usize], new as u32, "new_of inverts old_of");
        }
        for (new, &old) in old_of.iter().enumerate() {
            let mut row: Vec<u32> = adj.row(old as usize).iter().map(|&u| new_of[u as usize]).collect();
            row.sort_unstable();
            assert_eq!(graph.row(new), &row[..]);
        }
        // Labels that split a patch in two (not something growing makes) still number everything.
        let inner = *p.patches[1]
            .iter()
            .find(|&&v| v != seeds[1] && adj.row(v as usize).iter().all(|&u| p.labels[u as usize] == 1))
            .unwrap();
        let mut split = p.labels.clone();
        split[inner as usize] = 0;
        let (old_of, _, _) = patch_major(&adj, &split, &seeds);
        assert_eq!(*old_of.last().unwrap(), inner, "the piece no search reaches comes last");
        let mut seen = old_of.clone();
        seen.sort_unstable();
        assert!(seen.iter().enumerate().all(|(i, &v)| v == i as u32), "not a permutation");
    }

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
        let adj = crate::mesh::fixture("stanford-bunny.obj").adjacency();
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

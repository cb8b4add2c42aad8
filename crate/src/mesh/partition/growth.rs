//! Seeds and region growing: farthest-point seeds in hop distance, balanced growth from them (the
//! smallest patch claims next), and the Lloyd step that moves each seed to its patch's centre.
//!
//! Hop distances are small integers and ranks are a permutation, so every priority queue here is
//! a list per distance level whose members are taken in rank order: the same order a heap keyed
//! by (distance, rank) would give, at a fraction of its cost.

use crate::mesh::Adjacency;
use crate::numeric::buckets;
use std::cmp::Reverse;

/// Buffers shared by the steps of one partition, so the Lloyd rounds allocate nothing per patch.
pub(super) struct Scratch {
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
    pub(super) fn new(adj: &Adjacency, rank: &[u32]) -> Scratch {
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
pub(super) fn farthest_point_seeds(
    adj: &Adjacency,
    comp: &[u32],
    k: usize,
    rank: &[u32],
    scratch: &mut Scratch,
) -> Vec<u32> {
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
/// visited, and each is listed at its new level. Called once per seed (see [`refine_round`](super::colours::refine_round) for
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
/// as it is called once per Lloyd round (see [`refine_round`](super::colours::refine_round)).
#[inline(never)]
pub(super) fn grow(adj: &Adjacency, comp: &[u32], seeds: &[u32], labels: &mut [u32], base: u32, scratch: &mut Scratch) {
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
pub(super) fn centres(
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
    let starts = buckets::group_by_key(comp, k, |&v| (labels[v as usize] - base) as usize, members);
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

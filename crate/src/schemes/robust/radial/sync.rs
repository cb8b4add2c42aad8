//! The radial layer's frame search. A copy that lost part of its surface (a simplification, a
//! re-export that drops triangles) has its centroid and scale moved by a few lattice steps, and
//! the vertices it kept, still where the mark put them, then miss their lattices in the copy's
//! own frame. This finds the frame the mark was made in again, from the copy alone.

use super::{
    bit_at, frame, keyed, level_for_strength, read_level, stations_in, step, used, Frame, RadialRead, Stations,
};
use crate::numeric::vec3::{norm, sub};
use crate::schemes::key::Key;
use crate::schemes::robust::params::DEFAULT_STRENGTH;
use std::f64::consts::TAU;

/// How far the frame is searched, in lattice steps of the default strength's level: the
/// centroid moved by up to this many steps (of the scale) along each axis, the scale changed by
/// up to this many steps. gltfpack's simplification to half moved DamagedHelmet's, the Duck's and
/// the truck's frames by 3–6 steps; the benchmark's simplification by 30 %, by about one.
pub const SPAN: f64 = 8.0;

/// Spacing of the frames the bound pays for, in steps: the reading is taken on this grid only,
/// so it is one of `(2 · SPAN / GRID + 1)⁴` (161⁴, 20.3 nats) whatever the search looked at.
/// Snapped to it, a vertex's distance misses the best frame by at most a twentieth of a step
/// per offset.
const GRID: f64 = 0.1;

/// `ln` of the number of frames on the grid.
fn ln_frames() -> f64 {
    4.0 * (2.0 * (SPAN / GRID).round() + 1.0).ln()
}

/// Spacing of the first, coarsest grid over the whole span, in steps.
const COARSE: f64 = 2.0;

/// Finer grids, each around the best points of the one before, in steps: the pairs' grids
/// first, then the vertices'. The last is a third of [`GRID`], so the point it gives is near
/// the best frame on [`GRID`].
const FINER_PAIRS: [f64; 1] = [1.0];
const FINER: [f64; 5] = [0.5, 0.25, 0.125, 0.0625, 0.0313];

/// Points of the coarse grid carried to the finer ones: the best, apart from each other.
const CANDIDATES: usize = 4;

/// Most vertices, and most pairs of them, the pair grids sum over (every so many vertices
/// beyond that): the whole span's grid has 9⁴ points, and each deals every vertex again.
const MOST_PAIRED: usize = 3_000;
const MOST_PAIRS: usize = 40_000;

/// Most vertices the fine grids sum over (every so many beyond that).
const MOST_VERTICES: usize = 5_000;

/// A vertex as the search sees it: its direction from the centroid and its distance (in units
/// of the scale) in the copy's own frame, `k`. A frame moved by `θ` steps (the centroid by
/// `θ[0..3]` steps of the scale, the scale by `θ[3]` steps of itself) puts it, to first order,
/// `k · θ` steps nearer the centroid.
#[derive(Clone, Copy)]
struct Probe {
    k: [f64; 4],
}

/// What the search reads the probes with: the keyed shells and dithers, the own frame's
/// spread and the step.
struct Lattices<'a> {
    bits: &'a [u32],
    dither: &'a [f64],
    spread: f64,
    delta: f64,
}

impl Lattices<'_> {
    /// A probe's bit, dealt by its shell in the frame moved by `theta`, and its distance there
    /// to that bit's lattice of a 0, in steps.
    fn bit_and_psi(&self, p: &Probe, theta: &[f64; 4]) -> (usize, f64) {
        let shift = p.k[0] * theta[0] + p.k[1] * theta[1] + p.k[2] * theta[2] + p.k[3] * theta[3];
        let rho = p.k[3] - self.delta * shift;
        let bit = bit_at(rho, self.spread, self.bits);
        (bit, rho / self.delta - self.dither[bit])
    }
}

/// A complex number, `(re, im)`.
type C = (f64, f64);

fn mul(a: C, b: C) -> C {
    (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0)
}

/// `exp(2πi x)`, the phase of `x` steps.
fn turn(x: f64) -> C {
    let a = TAU * x;
    (a.cos(), a.sin())
}

/// The vertices of `now` (stations in the own frame of `positions`) as probes, every so many
/// beyond [`MOST_VERTICES`].
fn probes(positions: &[[f64; 3]], now: &Stations) -> Vec<Probe> {
    let stride = now.at.iter().flatten().count().div_ceil(MOST_VERTICES).max(1);
    positions
        .iter()
        .zip(&now.at)
        .filter_map(|(p, at)| {
            let (_, rho) = (*at)?;
            let q = sub(*p, now.centroid);
            let d = norm(q);
            (d > 0.0 && d.is_finite()).then(|| Probe { k: [q[0] / d, q[1] / d, q[2] / d, rho] })
        })
        .step_by(stride)
        .collect()
}

/// A grid of `(2 · half + 1)⁴` frame offsets `spacing` steps apart about `centre`.
#[derive(Clone, Copy)]
struct Grid {
    centre: [f64; 4],
    spacing: f64,
    half: usize,
}

impl Grid {
    fn side(&self) -> usize {
        2 * self.half + 1
    }

    fn len(&self) -> usize {
        self.side().pow(4)
    }

    /// Per axis `j` and grid index `i`, `exp(−2πi k_j (θ_j − centre_j))`: what a point's phase
    /// is, to first order, times its phase at the centre.
    fn factors(&self, k: &[f64; 4]) -> [Vec<C>; 4] {
        let offset = |i: usize| (i as f64 - self.half as f64) * self.spacing;
        [0, 1, 2, 3].map(|j| (0..self.side()).map(|i| turn(-k[j] * offset(i))).collect())
    }

    /// The offset at flat index `i` (the last axis fastest).
    fn point(&self, i: usize) -> [f64; 4] {
        let m = self.side();
        let mut theta = self.centre;
        let mut rest = i;
        for j in (0..4).rev() {
            theta[j] += (rest % m) as f64 * self.spacing - self.half as f64 * self.spacing;
            rest /= m;
        }
        theta
    }
}

/// How well the probes' phases agree at each point of `grid`, `|Σ_v exp(2πi psi_v(θ))|²`: high
/// only near the frame the mark was made in, where every vertex sits on the lattice of a 0 or
/// of a 1 (a third of a step on), so the phases of a copy whose payload has as many 1s as 0s
/// still add to half their count. Summed bit by bit, as the reading does, the peak would be 16
/// times lower against the same noise: a bit's vertices are a 64th of them. The bits are dealt
/// in the grid's centre; the other points' phases follow to first order, by products of
/// per-axis factors.
fn agreement(probes: &[Probe], lattices: &Lattices, grid: &Grid) -> Vec<f64> {
    let mut acc = vec![(0.0, 0.0); grid.len()];
    for p in probes {
        let z = turn(lattices.bit_and_psi(p, &grid.centre).1);
        let [a0, a1, a2, a3] = grid.factors(&p.k);
        let mut i = 0;
        for f0 in &a0 {
            let z0 = mul(z, *f0);
            for f1 in &a1 {
                let z1 = mul(z0, *f1);
                for f2 in &a2 {
                    let z2 = mul(z1, *f2);
                    for f3 in &a3 {
                        let z3 = mul(z2, *f3);
                        acc[i].0 += z3.0;
                        acc[i].1 += z3.1;
                        i += 1;
                    }
                }
            }
        }
    }
    acc.iter().map(|z| z.0 * z.0 + z.1 * z.1).collect()
}

/// The same agreement from pairs of nearby vertices alone, `Σ cos 2π(psi_v(θ) − psi_w(θ))`: the
/// terms of the sum above whose `Δk` is small, so it varies slowly with `θ` and a coarse grid
/// cannot step over its peak, where the whole sum's is a fraction of a step wide. Each point's
/// bits are dealt in its own frame: across the whole span, a vertex moves by several shells.
/// A phase is the product of per-axis factors of its distance and its bit's dither.
fn pair_agreement(probes: &[Probe], pairs: &[(u32, u32)], lattices: &Lattices, grid: &Grid) -> Vec<f64> {
    let m = grid.side();
    let dithers: Vec<C> = lattices.dither.iter().map(|d| turn(-d)).collect();
    // Per probe, the grid's per-axis factors, the first times the distance's own phase at the
    // centre.
    let axes: Vec<[Vec<C>; 4]> = probes
        .iter()
        .map(|p| {
            let base =
                turn(p.k[3] / lattices.delta - p.k[0..4].iter().zip(&grid.centre).map(|(k, c)| k * c).sum::<f64>());
            let mut axes = grid.factors(&p.k);
            axes[0].iter_mut().for_each(|f| *f = mul(base, *f));
            axes
        })
        .collect();
    let mut z012 = vec![(0.0, 0.0); probes.len()];
    let mut z = vec![(0.0, 0.0); probes.len()];
    let mut out = vec![0.0; grid.len()];
    let mut i = 0;
    for i0 in 0..m {
        for i1 in 0..m {
            for i2 in 0..m {
                for (v, a) in axes.iter().enumerate() {
                    z012[v] = mul(mul(a[0][i0], a[1][i1]), a[2][i2]);
                }
                for i3 in 0..m {
                    let theta = grid.point(i);
                    for (((z, p), a), z012) in z.iter_mut().zip(probes).zip(&axes).zip(&z012) {
                        let shift: f64 = (0..4).map(|j| p.k[j] * theta[j]).sum();
                        let bit = bit_at(p.k[3] - lattices.delta * shift, lattices.spread, lattices.bits);
                        *z = mul(mul(*z012, a[3][i3]), dithers[bit]);
                    }
                    out[i] = pairs
                        .iter()
                        .map(|&(a, b)| {
                            let (x, y) = (z[a as usize], z[b as usize]);
                            x.0 * y.0 + x.1 * y.1
                        })
                        .sum();
                    i += 1;
                }
            }
        }
    }
    out
}

/// Pairs of probes, by their indices.
type Pairs = Vec<(u32, u32)>;

/// The probes whose pairs the pair grids sum (every so many beyond [`MOST_PAIRS`] pairs), and
/// those pairs within `reach` of each other in `k` and within `reach / 2` (their indices into
/// the sample, in a fixed order), found by cells of the probes' positions (`ρ · u`).
fn pairs(probes: &[Probe], reach: f64) -> (Vec<Probe>, Pairs, Pairs) {
    let cell = |p: &Probe| [0, 1, 2].map(|j| (p.k[j] * p.k[3] / reach).floor() as i64);
    let find = |probes: &[Probe]| {
        let mut order: Vec<([i64; 3], usize)> = probes.iter().enumerate().map(|(i, p)| (cell(p), i)).collect();
        order.sort_unstable();
        let (mut near, mut nearest) = (Vec::new(), Vec::new());
        for (c, i) in &order {
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        let n = [c[0] + dx, c[1] + dy, c[2] + dz];
                        let from = order.partition_point(|(o, _)| *o < n);
                        for (o, j) in &order[from..] {
                            if *o != n {
                                break;
                            }
                            if j <= i {
                                continue;
                            }
                            let (a, b) = (&probes[*i], &probes[*j]);
                            let d2: f64 = (0..4).map(|t| (a.k[t] - b.k[t]).powi(2)).sum();
                            if d2 < reach * reach {
                                near.push((*i as u32, *j as u32));
                                if 4.0 * d2 < reach * reach {
                                    nearest.push((*i as u32, *j as u32));
                                }
                            }
                        }
                    }
                }
            }
        }
        near.sort_unstable();
        nearest.sort_unstable();
        (near, nearest)
    };
    let sample: Vec<Probe> = probes.iter().copied().step_by(probes.len().div_ceil(MOST_PAIRED).max(1)).collect();
    let (near, nearest) = find(&sample);
    let stride = ((near.len() as f64 / MOST_PAIRS as f64).sqrt().ceil() as usize).max(1);
    if stride == 1 {
        return (sample, near, nearest);
    }
    let sample: Vec<Probe> = sample.into_iter().step_by(stride).collect();
    let (near, nearest) = find(&sample);
    (sample, near, nearest)
}

/// The best point of `grid` by `score`.
fn best_point(grid: &Grid, score: &[f64]) -> [f64; 4] {
    let mut best = 0;
    for (i, s) in score.iter().enumerate() {
        if *s > score[best] {
            best = i;
        }
    }
    grid.point(best)
}

/// The `CANDIDATES` best points of `grid` by `score`, each more than one spacing from those
/// before it.
fn best_points(grid: &Grid, score: &[f64]) -> Vec<[f64; 4]> {
    let mut order: Vec<usize> = (0..score.len()).collect();
    order.sort_by(|a, b| score[*b].total_cmp(&score[*a]).then(a.cmp(b)));
    let mut out: Vec<[f64; 4]> = Vec::new();
    for i in order {
        let p = grid.point(i);
        let apart = |q: &[f64; 4]| (0..4).any(|j| (p[j] - q[j]).abs() > 1.5 * grid.spacing);
        if out.iter().all(apart) {
            out.push(p);
            if out.len() == CANDIDATES {
                break;
            }
        }
    }
    out
}

/// `frame` moved by `theta` steps of `delta`: the centroid by `theta[0..3]` steps of the scale,
/// the scale by `theta[3]` steps of itself.
fn moved(frame: Frame, theta: [f64; 4], delta: f64) -> Frame {
    let (c, scale, spread) = frame;
    ([0, 1, 2].map(|j| c[j] + scale * delta * theta[j]), scale * (1.0 + delta * theta[3]), spread)
}

/// Reads the radial layer of a suspect (`positions` welded, with `triangles`) under `key` in
/// the frame, near its own, where its vertices' distances fit the lattices of the default
/// strength's level best: the frame of a marked copy that lost part of its surface. The
/// reading is taken on a grid of frames (0.1 steps apart, within [`SPAN`]) and its bound
/// pays for every frame of that grid, on top of `weight`, this reading's share of the prior.
/// `None` for a surface without area.
pub fn read_resynchronised(
    key: &Key,
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    weight: f64,
) -> Option<RadialRead> {
    let level = level_for_strength(DEFAULT_STRENGTH, positions, triangles)?;
    let delta = step(level);
    let own = frame(positions, triangles)?;
    let (bits, dither) = keyed(key);
    // Which vertices the surface uses, for every frame the search reads.
    let used = used(positions.len(), triangles);
    let all = probes(positions, &stations_in(positions, &used, &bits, own));
    if all.is_empty() {
        return None;
    }
    let lattices = Lattices { bits: &bits, dither: &dither, spread: own.2, delta };
    // Coarse to fine: the nearby pairs over the whole span, then every vertex about the best
    // points. Each grid's spacing is a sixth of a period of the fastest term it sums (`|Δk|`
    // cycles a step), so its peak falls within half a spacing of a point.
    let (sample, near, nearest) = pairs(&all, 2.0 / (6.0 * COARSE));
    let whole = Grid { centre: [0.0; 4], spacing: COARSE, half: (SPAN / COARSE).ceil() as usize };
    let coarse = pair_agreement(&sample, &nearest, &lattices, &whole);
    let mut found = best_points(&whole, &coarse);
    for spacing in FINER_PAIRS {
        for theta in &mut found {
            let grid = Grid { centre: *theta, spacing, half: 1 };
            *theta = best_point(&grid, &pair_agreement(&sample, &near, &lattices, &grid));
        }
    }
    for theta in &mut found {
        for spacing in FINER {
            let grid = Grid { centre: *theta, spacing, half: 1 };
            *theta = best_point(&grid, &agreement(&all, &lattices, &grid));
        }
    }
    let ln_frames = ln_frames();
    let limit = (SPAN / GRID).round();
    let mut best: Option<RadialRead> = None;
    for theta in found {
        // The reading is on the grid the bound pays for, at the point nearest the search's and
        // its neighbours: the phases' peak and the reading's best point can be a grid step
        // apart (Spot simplified by 30 % read 39 bits wrong at the best candidate's nearest
        // point alone, under one key of three).
        let snapped = Grid { centre: theta.map(|x| (x / GRID).round() * GRID), spacing: GRID, half: 1 };
        for i in 0..snapped.len() {
            let point = snapped.point(i);
            if point.iter().any(|x| (x / GRID).round().abs() > limit) {
                continue;
            }
            let now = stations_in(positions, &used, &bits, moved(own, point, delta));
            let mut r = read_level(&now, &dither, level, weight);
            r.ln_p = (r.ln_p + ln_frames).min(0.0);
            if best.as_ref().is_none_or(|b| r.ln_p < b.ln_p) {
                best = Some(r);
            }
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::super::tests::blob;
    use super::super::{embed, read};
    use super::*;

    type Holed = (Vec<[f64; 3]>, Vec<[f64; 3]>, Vec<[u32; 3]>, Key);

    /// The blob unmarked and marked at the default strength's level, its triangles without
    /// those within `hole` of one of its vertices (a copy that lost a small piece of its
    /// surface, which moves its frame by a few steps), and the key.
    fn holed(payload: u64, hole: f64) -> Holed {
        let (p, t) = blob(5);
        let key = Key::from_passphrase("frames");
        let level = level_for_strength(DEFAULT_STRENGTH, &p, &t).unwrap();
        let mut marked = p.clone();
        embed(&key, payload, &mut marked, &t, level);
        let centre = marked[100];
        let kept =
            t.iter().filter(|tri| tri.iter().all(|&i| norm(sub(marked[i as usize], centre)) > hole)).copied().collect();
        (p, marked, kept, key)
    }

    #[test]
    fn a_copy_that_lost_a_piece_reads_in_the_frame_it_was_marked_in() {
        let payload = 0x5a5a_0ff0_1234_8765;
        let (_, marked, kept, key) = holed(payload, 0.07);
        let (own, whole) = (frame(&marked, &kept).unwrap(), frame(&marked, &blob(5).1).unwrap());
        let delta = step(level_for_strength(DEFAULT_STRENGTH, &marked, &kept).unwrap());
        let moved = norm(sub(own.0, whole.0)) / (own.1 * delta);
        assert!(moved > 1.0 && moved < SPAN, "the centroid moved by {moved} steps");
        let as_is = read(&key, &marked, &kept, 1.0).unwrap();
        assert!(as_is.ln_p > -10.0, "{as_is:?}");
        let r = read_resynchronised(&key, &marked, &kept, 1.0).unwrap();
        assert_eq!(r.payload, payload);
        assert!(r.ln_p < -30.0, "{r:?}");
    }

    #[test]
    fn an_unmarked_copy_or_another_key_finds_no_frame() {
        let (unmarked, marked, kept, key) = holed(0x0f0f_1234_5678_9abc, 0.07);
        let r = read_resynchronised(&key, &unmarked, &kept, 1.0).unwrap();
        assert!(r.ln_p > -10.0, "{r:?}");
        let r = read_resynchronised(&Key::from_passphrase("another"), &marked, &kept, 1.0).unwrap();
        assert!(r.ln_p > -10.0, "{r:?}");
    }
}

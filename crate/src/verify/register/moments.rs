//! Moments of a surface or a point set (centroid, principal axes, variances, skewness) and the
//! starting poses built from them: the 24 proper axis maps that match a suspect's principal axes
//! to the original's, and the moments of the parts of the original a plane crop could leave.

// Matrix and moment arithmetic reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use crate::numeric::dense::sym_eigen;
use crate::numeric::mat3::det3;
use crate::numeric::vec3::{cross, dot, sub};

/// Centroid, principal axes and shape statistics of a surface (area-weighted over triangles)
/// or of a point set.
#[derive(Debug, Clone, Copy)]
pub(in crate::verify) struct Moments {
    pub(in crate::verify) centroid: [f64; 3],
    /// Principal axes as columns, right-handed, by decreasing variance.
    pub(in crate::verify) axes: [[f64; 3]; 3],
    /// Variances along the axes, decreasing.
    pub(in crate::verify) eigen: [f64; 3],
    /// Total variance (trace of the covariance).
    pub(in crate::verify) spread: f64,
    /// Surface area (0 for a point set).
    pub(in crate::verify) area: f64,
    /// Skewness E[u³]/σ³ of the coordinate u along each axis (sign follows the axis).
    pub(in crate::verify) skew: [f64; 3],
}

impl Moments {
    /// How unlikely it is that a surface with moments `s` is this shape, in any pose: the
    /// statistics of [`Moments::pose_distance`] with the skewness taken without its sign, which
    /// only a pose gives.
    pub(in crate::verify) fn shape_distance(&self, s: &Moments) -> f64 {
        self.distance(s, &[(0, 1.0), (1, 1.0), (2, 1.0)], |theirs, _, mine| (theirs.abs() - mine.abs()).powi(2))
    }

    /// How unlikely it is that the suspect with moments `s` is this shape, posed so that the
    /// suspect's axis `j` goes to this shape's axis `perm[j].0` with sign `perm[j].1`: squared
    /// differences of scale-free statistics (log variance shares, signed skewness, log
    /// variance/area), all unchanged by similarity transforms.
    pub(super) fn pose_distance(&self, s: &Moments, perm: &[(usize, f64); 3]) -> f64 {
        self.distance(s, perm, |theirs, sign, mine| (sign * theirs - mine).powi(2))
    }

    /// The distances' sum over axes paired by `perm` (as in [`Moments::pose_distance`]), with
    /// `skew(suspect's skewness, sign, this shape's skewness)` as each pair's skewness term.
    fn distance(&self, s: &Moments, perm: &[(usize, f64); 3], skew: impl Fn(f64, f64, f64) -> f64) -> f64 {
        // Symmetric relative difference: like a log ratio for close values, but arithmetic only.
        let rel = |a: f64, b: f64| {
            let (a, b) = (a.max(1e-12), b.max(1e-12));
            ((a - b) / (a + b)).powi(2)
        };
        let mut d = 0.0;
        for (j, &(k, sign)) in perm.iter().enumerate() {
            d += 4.0 * rel(s.eigen[j] / s.spread, self.eigen[k] / self.spread);
            d += skew(s.skew[j], sign, self.skew[k]);
        }
        if self.area > 0.0 && s.area > 0.0 {
            d += 4.0 * rel(s.spread / s.area, self.spread / self.area);
        }
        d
    }
}

/// Area-weighted moments of a triangle surface (point moments when it has no area).
pub(in crate::verify) fn surface_moments(points: &[[f64; 3]], triangles: &[[u32; 3]]) -> Moments {
    let mut area_sum = 0.0;
    let mut m1 = [0.0; 3];
    let mut m2 = [[0.0; 3]; 3];
    let area_of = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
        let n = cross(sub(b, a), sub(c, a));
        0.5 * dot(n, n).sqrt()
    };
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let area = area_of(a, b, c);
        if area == 0.0 {
            continue;
        }
        let s = [a[0] + b[0] + c[0], a[1] + b[1] + c[1], a[2] + b[2] + c[2]];
        area_sum += area;
        for i in 0..3 {
            m1[i] += area * s[i] / 3.0;
            for j in 0..3 {
                // ∫ x xᵀ dA over a triangle = A/12 · (Σ vᵢvᵢᵀ + s sᵀ).
                m2[i][j] += area / 12.0 * (a[i] * a[j] + b[i] * b[j] + c[i] * c[j] + s[i] * s[j]);
            }
        }
    }
    if area_sum == 0.0 {
        let pts: Vec<[f64; 3]> = triangles.iter().flat_map(|t| t.map(|i| points[i as usize])).collect();
        return point_moments(&pts, 0.0);
    }
    let mut m = finish_moments(area_sum, m1, m2, area_sum);
    // Third moments along the axes: for a linear u over a triangle with corner values a, b, c,
    // the mean of u³ is (Σa³ + Σa²b over ordered pairs + abc)/10.
    let mut m3 = [0.0; 3];
    for t in triangles {
        let [a, b, c] = t.map(|i| points[i as usize]);
        let area = area_of(a, b, c);
        for k in 0..3 {
            let e = [m.axes[0][k], m.axes[1][k], m.axes[2][k]];
            let (x, y, z) = (dot(sub(a, m.centroid), e), dot(sub(b, m.centroid), e), dot(sub(c, m.centroid), e));
            let cube = x * x * x + y * y * y + z * z * z;
            let mixed = x * x * (y + z) + y * y * (x + z) + z * z * (x + y) + x * y * z;
            m3[k] += area * (cube + mixed) / 10.0;
        }
    }
    set_skew(&mut m, m3.map(|v| v / area_sum));
    m
}

/// Shares of the original a plane crop may leave, for the part moments.
pub(super) const PART_SHARES: [f64; 12] = [0.40, 0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75, 0.80, 0.85, 0.90, 0.95];

/// Moments of the parts of the sample set `samples` on the low side of planes: for each of the
/// [`directions`], the samples below each quantile of [`PART_SHARES`], with `share · area`
/// recorded as the part's area. The same numbers as [`point_moments`] of each part, for a
/// fraction of the work: the first and second moments are running sums along the sorted
/// samples (the same additions in the same order as summing each part from scratch), and a
/// direction's opposite starts its sort from the reverse of the first one's order.
pub(super) fn part_moments(samples: &[[f64; 3]], area: f64) -> Vec<Moments> {
    let dirs = directions();
    let n = samples.len();
    let mut parts = Vec::with_capacity(dirs.len() * PART_SHARES.len());
    if n == 0 {
        return parts;
    }
    let ends = PART_SHARES.map(|share| ((share * n as f64).round() as usize).clamp(1, n));
    let mut sorted: Vec<Vec<u32>> = vec![Vec::new(); dirs.len()];
    let mut keys = vec![0.0; n];
    for (di, &d) in dirs.iter().enumerate() {
        for (key, &p) in keys.iter_mut().zip(samples) {
            *key = dot(p, d);
        }
        // The opposite direction's order reversed is this one's, up to the tie order (and signs
        // of zero), which the sort then repairs in about one pass over nearly sorted input.
        let mut order: Vec<u32> = match dirs[..di].iter().position(|&e| e == [-d[0], -d[1], -d[2]]) {
            Some(o) => sorted[o].iter().rev().copied().collect(),
            None => (0..n as u32).collect(),
        };
        order.sort_by(|&a, &b| keys[a as usize].total_cmp(&keys[b as usize]).then(a.cmp(&b)));
        let mut m1 = [0.0; 3];
        let mut m2 = [[0.0; 3]; 3];
        let mut done = 0;
        for (share, &k) in PART_SHARES.iter().zip(&ends) {
            for &i in &order[done..k] {
                let p = samples[i as usize];
                for a in 0..3 {
                    m1[a] += p[a];
                    for b in 0..3 {
                        m2[a][b] += p[a] * p[b];
                    }
                }
            }
            done = k;
            let mut m = finish_moments(k as f64, m1, m2, share * area);
            let mut m3 = [0.0; 3];
            for &i in &order[..k] {
                let d = sub(samples[i as usize], m.centroid);
                for (a, acc) in m3.iter_mut().enumerate() {
                    let u = d[0] * m.axes[0][a] + d[1] * m.axes[1][a] + d[2] * m.axes[2][a];
                    *acc += u * u * u;
                }
            }
            set_skew(&mut m, m3.map(|v| v / k as f64));
            parts.push(m);
        }
        sorted[di] = order;
    }
    parts
}

/// Moments of a point set with equal weights; `area` is recorded for the signature.
pub(super) fn point_moments(points: &[[f64; 3]], area: f64) -> Moments {
    let mut m1 = [0.0; 3];
    let mut m2 = [[0.0; 3]; 3];
    for p in points {
        for i in 0..3 {
            m1[i] += p[i];
            for j in 0..3 {
                m2[i][j] += p[i] * p[j];
            }
        }
    }
    let mut m = finish_moments(points.len() as f64, m1, m2, area);
    let mut m3 = [0.0; 3];
    for p in points {
        let d = sub(*p, m.centroid);
        for (k, acc) in m3.iter_mut().enumerate() {
            let u = d[0] * m.axes[0][k] + d[1] * m.axes[1][k] + d[2] * m.axes[2][k];
            *acc += u * u * u;
        }
    }
    let n = points.len().max(1) as f64;
    set_skew(&mut m, m3.map(|v| v / n));
    m
}

fn set_skew(m: &mut Moments, m3: [f64; 3]) {
    for k in 0..3 {
        let var = m.eigen[k];
        // A flat direction has no meaningful skewness.
        m.skew[k] = if var > 1e-9 * m.spread && var > 0.0 { m3[k] / (var * var.sqrt()) } else { 0.0 };
    }
}

fn finish_moments(w_sum: f64, m1: [f64; 3], m2: [[f64; 3]; 3], area: f64) -> Moments {
    let w = w_sum.max(f64::MIN_POSITIVE);
    let c = [m1[0] / w, m1[1] / w, m1[2] / w];
    let mut cov = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            cov[i][j] = m2[i][j] / w - c[i] * c[j];
        }
    }
    let (vals, mut axes) = sym_eigen::<3>(cov);
    if det3(&axes) < 0.0 {
        for row in axes.iter_mut() {
            row[2] = -row[2];
        }
    }
    let eigen = vals.map(|v| v.max(0.0));
    Moments { centroid: c, axes, eigen, spread: eigen.iter().sum::<f64>().max(f64::MIN_POSITIVE), area, skew: [0.0; 3] }
}

/// A signed axis permutation: its matrix and, per coordinate axis, the axis and sign it goes to.
pub(super) type AxisMap = ([[f64; 3]; 3], [(usize, f64); 3]);

/// The 24 proper rotations that permute and flip the coordinate axes, each with the axis and
/// sign it sends every coordinate axis to (`m·e_j = sign·e_k`).
pub(super) fn axis_candidates() -> Vec<AxisMap> {
    let perms = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [1, 2, 0], [2, 0, 1], [2, 1, 0]];
    let mut out = Vec::with_capacity(24);
    for p in perms {
        for signs in 0..8u32 {
            let mut m = [[0.0; 3]; 3];
            for (r, &c) in p.iter().enumerate() {
                m[r][c] = if signs >> r & 1 == 1 { -1.0 } else { 1.0 };
            }
            if det3(&m) > 0.0 {
                let mut map = [(0usize, 1.0f64); 3];
                for (r, &c) in p.iter().enumerate() {
                    map[c] = (r, m[r][c]);
                }
                out.push((m, map));
            }
        }
    }
    out
}

/// 162 well-spread unit directions (the vertices of an icosahedron subdivided twice, at most
/// about 9° from any direction), symmetric under negation, for the planes of the part moments.
pub(super) fn directions() -> Vec<[f64; 3]> {
    let phi = (1.0 + 5f64.sqrt()) / 2.0;
    let unit = |p: [f64; 3]| {
        let l = dot(p, p).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    let mut v: Vec<[f64; 3]> = Vec::new();
    for a in [-1.0, 1.0] {
        for b in [-phi, phi] {
            v.push(unit([0.0, a, b]));
            v.push(unit([a, b, 0.0]));
            v.push(unit([b, 0.0, a]));
        }
    }
    // Faces: triples of mutually adjacent vertices (edge length of the unit icosahedron).
    let edge2 = {
        let d = sub(
            v[0],
            v[1..]
                .iter()
                .copied()
                .min_by(|p, q| {
                    let (dp, dq) = (sub(v[0], *p), sub(v[0], *q));
                    dot(dp, dp).total_cmp(&dot(dq, dq))
                })
                .unwrap_or(v[0]),
        );
        dot(d, d)
    };
    let adj = |p: [f64; 3], q: [f64; 3]| {
        let d = sub(p, q);
        (dot(d, d) - edge2).abs() < 1e-9
    };
    let mut faces: Vec<[[f64; 3]; 3]> = Vec::new();
    for i in 0..12 {
        for j in i + 1..12 {
            for k in j + 1..12 {
                if adj(v[i], v[j]) && adj(v[j], v[k]) && adj(v[i], v[k]) {
                    faces.push([v[i], v[j], v[k]]);
                }
            }
        }
    }
    for _ in 0..2 {
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            // Midpoints are computed symmetrically, so shared edges give identical points.
            let m = |p: [f64; 3], q: [f64; 3]| unit([p[0] + q[0], p[1] + q[1], p[2] + q[2]]);
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let mut out: Vec<[f64; 3]> = faces.iter().flatten().copied().collect();
    out.sort_by(|p, q| p[0].total_cmp(&q[0]).then(p[1].total_cmp(&q[1])).then(p[2].total_cmp(&q[2])));
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::super::sampling::surface_samples;
    use super::*;

    #[test]
    fn part_moments_match_the_moments_of_each_part() {
        // A bumpy sphere's surface samples, as `Reference::new` takes them.
        let (pos, tris) = {
            let (nu, nv) = (24usize, 12usize);
            let mut pos = Vec::new();
            for j in 0..=nv {
                for i in 0..nu {
                    let (u, v) =
                        (i as f64 / nu as f64 * std::f64::consts::TAU, j as f64 / nv as f64 * std::f64::consts::PI);
                    let r = 1.0 + 0.2 * (3.0 * u).sin() * v.sin() + 0.1 * v.cos();
                    pos.push([r * v.sin() * u.cos(), 0.7 * r * v.sin() * u.sin(), 1.3 * r * v.cos()]);
                }
            }
            let mut tris = Vec::new();
            for j in 0..nv as u32 {
                for i in 0..nu as u32 {
                    let (a, b) = (j * nu as u32 + i, j * nu as u32 + (i + 1) % nu as u32);
                    tris.push([a, b, a + nu as u32]);
                    tris.push([b, b + nu as u32, a + nu as u32]);
                }
            }
            (pos, tris)
        };
        let (samples, _) = surface_samples(&pos, &tris, 500);
        let parts = part_moments(&samples, 2.0);
        let dirs = directions();
        assert_eq!(parts.len(), dirs.len() * PART_SHARES.len());
        let bits = |m: &Moments| {
            let mut v: Vec<u64> = m.centroid.iter().chain(m.axes.iter().flatten()).map(|x| x.to_bits()).collect();
            v.extend(m.eigen.iter().chain(&m.skew).chain([&m.spread, &m.area]).map(|x| x.to_bits()));
            v
        };
        for (di, d) in dirs.iter().enumerate() {
            let mut keyed: Vec<(f64, usize)> = samples.iter().enumerate().map(|(i, &p)| (dot(p, *d), i)).collect();
            keyed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (si, share) in PART_SHARES.iter().enumerate() {
                let k = ((share * keyed.len() as f64).round() as usize).clamp(1, keyed.len());
                let subset: Vec<[f64; 3]> = keyed[..k].iter().map(|&(_, i)| samples[i]).collect();
                let direct = point_moments(&subset, share * 2.0);
                assert_eq!(bits(&parts[di * PART_SHARES.len() + si]), bits(&direct), "direction {di}, share {share}");
            }
        }
    }

    #[test]
    fn axis_candidates_are_the_24_proper_axis_maps() {
        let c = axis_candidates();
        assert_eq!(c.len(), 24);
        for (m, map) in &c {
            assert!((det3(m) - 1.0).abs() < 1e-12);
            for (j, &(k, sign)) in map.iter().enumerate() {
                assert_eq!(m[k][j], sign);
            }
        }
    }
}

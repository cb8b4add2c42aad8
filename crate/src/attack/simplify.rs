//! Simplification attack: Garland–Heckbert quadric-error edge collapse with a heap. Collapses
//! keep the mesh manifold where it is (link condition, no pinching of two boundaries), never flip
//! or flatten a face, and boundaries are held by perpendicular constraint planes.

use crate::error::Result;
use crate::mesh::{face_normals, RawMesh, WeldedMesh};
use crate::numeric::vec3::{cross, dot, sub};
use std::cmp::Ordering;
use std::collections::BinaryHeap;

/// Weight of a boundary edge's constraint plane relative to a face's area weight (both scale as
/// length², so the ratio does not depend on the mesh's units).
const BOUNDARY_WEIGHT: f64 = 100.0;
/// A collapse may turn no surviving face's normal by more than acos(this) (about 72°): a flip is
/// an extreme case, and forbidding large turns also keeps later collapses from flipping faces.
const MIN_NORMAL_COS: f64 = 0.3;
/// A face may never turn more than 90° away from the input face it descends from, however many
/// collapses move its corners: the guarantee that the output has no flipped faces.
const MIN_SOURCE_COS: f64 = 0.0;
/// Smallest allowed shape quality 4√3·area / Σ edge² (1 for equilateral) of a new face, so no
/// collapse creates a sliver whose normal the next collapse would turn over.
const MIN_QUALITY: f64 = 0.02;

/// Removes `percent` % of the faces of the welded mesh (rounded to the nearest face count).
pub fn simplify_share(mesh: &RawMesh, percent: f64) -> Result<RawMesh> {
    let w = WeldedMesh::weld(mesh)?;
    let f = w.triangles.len();
    let target = ((1.0 - percent / 100.0) * f as f64).round() as usize;
    Ok(simplify_to(&w.positions, &w.triangles, target))
}

/// Collapses edges in order of quadric error until at most `target_faces` faces remain (or no
/// collapse is allowed any more). Returns the compacted mesh; survivors keep their relative order.
pub fn simplify_to(positions: &[[f64; 3]], triangles: &[[u32; 3]], target_faces: usize) -> RawMesh {
    simplify_tracked(positions, triangles, target_faces).0
}

/// Like [`simplify_to`], also returning for each output face the index of the input face it is
/// (a collapse moves corners of surviving faces but never renumbers them).
pub fn simplify_tracked(positions: &[[f64; 3]], triangles: &[[u32; 3]], target_faces: usize) -> (RawMesh, Vec<u32>) {
    let mut s = Simplifier::new(positions, triangles);
    s.run(target_faces);
    let mut kept = Vec::with_capacity(s.faces_alive);
    let mut origin = Vec::with_capacity(s.faces_alive);
    for (f, t) in s.tris.iter().enumerate() {
        if s.alive[f] {
            kept.push(*t);
            origin.push(f as u32);
        }
    }
    (RawMesh::compact(&s.pos, &kept), origin)
}

/// Symmetric 4×4 quadric as its 10 upper-triangle entries:
/// `[aa, ab, ac, ad, bb, bc, bd, cc, cd, dd]`.
type Quadric = [f64; 10];

fn plane_quadric(n: [f64; 3], d: f64, w: f64) -> Quadric {
    let [a, b, c] = n;
    [w * a * a, w * a * b, w * a * c, w * a * d, w * b * b, w * b * c, w * b * d, w * c * c, w * c * d, w * d * d]
}

fn add_q(q: &mut Quadric, r: &Quadric) {
    for k in 0..10 {
        q[k] += r[k];
    }
}

/// vᵀAv + 2bᵀv + c.
fn eval_q(q: &Quadric, v: [f64; 3]) -> f64 {
    let [x, y, z] = v;
    q[0] * x * x
        + 2.0 * q[1] * x * y
        + 2.0 * q[2] * x * z
        + q[4] * y * y
        + 2.0 * q[5] * y * z
        + q[7] * z * z
        + 2.0 * (q[3] * x + q[6] * y + q[8] * z)
        + q[9]
}

fn a_times(q: &Quadric, v: [f64; 3]) -> [f64; 3] {
    [
        q[0] * v[0] + q[1] * v[1] + q[2] * v[2],
        q[1] * v[0] + q[4] * v[1] + q[5] * v[2],
        q[2] * v[0] + q[5] * v[1] + q[7] * v[2],
    ]
}

/// The point minimising the quadric, when the system is well conditioned and the point lies near
/// the edge `[p, r]`; otherwise the minimiser on the edge itself.
fn optimal_point(q: &Quadric, p: [f64; 3], r: [f64; 3]) -> [f64; 3] {
    let (a, b, c, d, e, f) = (q[0], q[1], q[2], q[4], q[5], q[7]);
    let det = a * (d * f - e * e) - b * (b * f - c * e) + c * (b * e - c * d);
    let fro = (a * a + d * d + f * f + 2.0 * (b * b + c * c + e * e)).sqrt();
    let mid = [0.5 * (p[0] + r[0]), 0.5 * (p[1] + r[1]), 0.5 * (p[2] + r[2])];
    let edge = sub(r, p);
    let len2 = dot(edge, edge);
    if det.abs() > 1e-9 * fro * fro * fro {
        let rhs = [-q[3], -q[6], -q[8]];
        let inv = 1.0 / det;
        let x = [
            inv * (rhs[0] * (d * f - e * e) - b * (rhs[1] * f - e * rhs[2]) + c * (rhs[1] * e - d * rhs[2])),
            inv * (a * (rhs[1] * f - e * rhs[2]) - rhs[0] * (b * f - c * e) + c * (b * rhs[2] - rhs[1] * c)),
            inv * (a * (d * rhs[2] - rhs[1] * e) - b * (b * rhs[2] - rhs[1] * c) + rhs[0] * (b * e - c * d)),
        ];
        let off = sub(x, mid);
        if x.iter().all(|v| v.is_finite()) && dot(off, off) <= len2 {
            return x;
        }
    }
    // Minimise along the edge: Q(p + t·e) is a quadratic in t.
    let ae = a_times(q, edge);
    let eae = dot(edge, ae);
    let ap = a_times(q, p);
    let slope = dot(edge, [ap[0] + q[3], ap[1] + q[6], ap[2] + q[8]]);
    if eae > 0.0 {
        let t = (-slope / eae).clamp(0.0, 1.0);
        return [p[0] + t * edge[0], p[1] + t * edge[1], p[2] + t * edge[2]];
    }
    let mut best = p;
    let mut bc = eval_q(q, p);
    for v in [mid, r] {
        let c = eval_q(q, v);
        if c < bc {
            bc = c;
            best = v;
        }
    }
    best
}

/// A collapse candidate; the heap pops the cheapest, ties by vertex pair.
#[derive(Debug, Clone, Copy)]
struct Cand {
    cost: f64,
    a: u32,
    b: u32,
    va: u32,
    vb: u32,
    pos: [f64; 3],
}

impl PartialEq for Cand {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o) == Ordering::Equal
    }
}
impl Eq for Cand {}
impl PartialOrd for Cand {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Cand {
    fn cmp(&self, o: &Self) -> Ordering {
        // Reversed: BinaryHeap is a max-heap and we want the smallest cost first.
        o.cost.total_cmp(&self.cost).then(o.a.cmp(&self.a)).then(o.b.cmp(&self.b))
    }
}

struct Simplifier {
    pos: Vec<[f64; 3]>,
    tris: Vec<[u32; 3]>,
    alive: Vec<bool>,
    /// Unit normal of each input face.
    source_normal: Vec<[f64; 3]>,
    /// Alive faces around each vertex.
    vf: Vec<Vec<u32>>,
    quadric: Vec<Quadric>,
    version: Vec<u32>,
    dead: Vec<bool>,
    boundary: Vec<bool>,
    faces_alive: usize,
    heap: BinaryHeap<Cand>,
    // Scratch buffers reused by every check.
    na: Vec<u32>,
    nb: Vec<u32>,
    shared: Vec<u32>,
}

impl Simplifier {
    fn new(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Simplifier {
        let n = positions.len();
        let mut vf: Vec<Vec<u32>> = vec![Vec::new(); n];
        for (f, t) in triangles.iter().enumerate() {
            for &i in t {
                vf[i as usize].push(f as u32);
            }
        }
        let mut quadric = vec![[0.0; 10]; n];
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let nrm = cross(sub(b, a), sub(c, a));
            let l = dot(nrm, nrm).sqrt();
            if l == 0.0 {
                continue;
            }
            let u = [nrm[0] / l, nrm[1] / l, nrm[2] / l];
            let q = plane_quadric(u, -dot(u, a), 0.5 * l);
            for &i in t {
                add_q(&mut quadric[i as usize], &q);
            }
        }
        let topo = crate::mesh::EdgeTopology::new(triangles);
        let mut boundary = vec![false; n];
        for (e, &[a, b]) in topo.edges.iter().enumerate() {
            let faces = topo.faces_of(e);
            if faces.len() != 1 {
                continue;
            }
            boundary[a as usize] = true;
            boundary[b as usize] = true;
            let t = triangles[faces[0] as usize];
            let [p0, p1, p2] = t.map(|i| positions[i as usize]);
            let fnrm = cross(sub(p1, p0), sub(p2, p0));
            let (pa, pb) = (positions[a as usize], positions[b as usize]);
            let m = cross(sub(pb, pa), fnrm);
            let ml = dot(m, m).sqrt();
            if ml == 0.0 {
                continue;
            }
            let u = [m[0] / ml, m[1] / ml, m[2] / ml];
            let e = sub(pb, pa);
            let q = plane_quadric(u, -dot(u, pa), BOUNDARY_WEIGHT * dot(e, e));
            add_q(&mut quadric[a as usize], &q);
            add_q(&mut quadric[b as usize], &q);
        }
        let source_normal = face_normals(positions, triangles);
        let mut s = Simplifier {
            pos: positions.to_vec(),
            tris: triangles.to_vec(),
            alive: vec![true; triangles.len()],
            source_normal,
            vf,
            quadric,
            version: vec![0; n],
            dead: vec![false; n],
            boundary,
            faces_alive: triangles.len(),
            heap: BinaryHeap::new(),
            na: Vec::new(),
            nb: Vec::new(),
            shared: Vec::new(),
        };
        for &[a, b] in &topo.edges {
            s.push(a, b);
        }
        s
    }

    fn push(&mut self, a: u32, b: u32) {
        let (a, b) = (a.min(b), a.max(b));
        let mut q = self.quadric[a as usize];
        add_q(&mut q, &self.quadric[b as usize]);
        let p = optimal_point(&q, self.pos[a as usize], self.pos[b as usize]);
        let cost = eval_q(&q, p).max(0.0);
        self.heap.push(Cand { cost, a, b, va: self.version[a as usize], vb: self.version[b as usize], pos: p });
    }

    fn neighbours(&self, v: u32, out: &mut Vec<u32>) {
        out.clear();
        for &f in &self.vf[v as usize] {
            for &i in &self.tris[f as usize] {
                if i != v {
                    out.push(i);
                }
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    fn run(&mut self, target: usize) {
        loop {
            let mut progress = false;
            while self.faces_alive > target {
                let Some(c) = self.heap.pop() else { break };
                let (a, b) = (c.a as usize, c.b as usize);
                if self.dead[a] || self.dead[b] || self.version[a] != c.va || self.version[b] != c.vb {
                    continue;
                }
                if self.try_collapse(c.a, c.b, c.pos) {
                    progress = true;
                }
            }
            if self.faces_alive <= target || !progress {
                return;
            }
            // Collapses refused earlier may be allowed now that their neighbourhood changed:
            // queue every remaining edge again and go on.
            self.heap.clear();
            let mut edges: Vec<(u32, u32)> = Vec::new();
            for (f, t) in self.tris.iter().enumerate() {
                if self.alive[f] {
                    for k in 0..3 {
                        let (x, y) = (t[k], t[(k + 1) % 3]);
                        edges.push((x.min(y), x.max(y)));
                    }
                }
            }
            edges.sort_unstable();
            edges.dedup();
            for (x, y) in edges {
                self.push(x, y);
            }
        }
    }

    /// Checks the collapse of edge `(a, b)` to `p` and performs it when allowed.
    fn try_collapse(&mut self, a: u32, b: u32, p: [f64; 3]) -> bool {
        // Faces on the edge.
        let mut shared = std::mem::take(&mut self.shared);
        shared.clear();
        for &f in &self.vf[a as usize] {
            if self.tris[f as usize].contains(&b) {
                shared.push(f);
            }
        }
        let ok = self.allowed(a, b, p, &shared);
        if ok {
            self.collapse(a, b, p, &shared);
        }
        self.shared = shared;
        ok
    }

    fn allowed(&mut self, a: u32, b: u32, p: [f64; 3], shared: &[u32]) -> bool {
        if shared.is_empty() || shared.len() > 2 {
            return false;
        }
        if shared.len() == 2 && self.boundary[a as usize] && self.boundary[b as usize] {
            // An interior edge between two boundary points: collapsing it pinches the surface.
            return false;
        }
        // Link condition: the common neighbours of a and b are exactly the corners opposite the
        // edge, otherwise the collapse makes a non-manifold edge or vertex.
        let mut na = std::mem::take(&mut self.na);
        let mut nb = std::mem::take(&mut self.nb);
        self.neighbours(a, &mut na);
        self.neighbours(b, &mut nb);
        let mut common = 0usize;
        let (mut i, mut j) = (0, 0);
        while i < na.len() && j < nb.len() {
            match na[i].cmp(&nb[j]) {
                Ordering::Less => i += 1,
                Ordering::Greater => j += 1,
                Ordering::Equal => {
                    common += 1;
                    i += 1;
                    j += 1;
                }
            }
        }
        // A closed component with 4 vertices (a tetrahedron) would fold onto itself.
        let tiny = na.len() + nb.len() - common <= 4 && shared.len() == 2;
        self.na = na;
        self.nb = nb;
        if common != shared.len() || tiny {
            return false;
        }
        // Faces that survive with a moved corner must not turn over or degenerate.
        for v in [a, b] {
            for &f in &self.vf[v as usize] {
                if shared.contains(&f) {
                    continue;
                }
                let t = self.tris[f as usize];
                let old = t.map(|i| self.pos[i as usize]);
                let new = t.map(|i| if i == a || i == b { p } else { self.pos[i as usize] });
                let n0 = cross(sub(old[1], old[0]), sub(old[2], old[0]));
                let n1 = cross(sub(new[1], new[0]), sub(new[2], new[0]));
                let l0 = dot(n0, n0).sqrt();
                let l1 = dot(n1, n1).sqrt();
                if l1 == 0.0
                    || dot(n0, n1) < MIN_NORMAL_COS * l0 * l1
                    || dot(self.source_normal[f as usize], n1) < MIN_SOURCE_COS * l1
                {
                    return false;
                }
                let e2: f64 = (0..3)
                    .map(|k| {
                        let d = sub(new[(k + 1) % 3], new[k]);
                        dot(d, d)
                    })
                    .sum();
                // 4√3·area = 2√3·|n1|.
                if 2.0 * 3f64.sqrt() * l1 < MIN_QUALITY * e2 {
                    return false;
                }
            }
        }
        true
    }

    fn collapse(&mut self, a: u32, b: u32, p: [f64; 3], shared: &[u32]) {
        let (k, r) = (a.min(b), a.max(b));
        for &f in shared {
            self.alive[f as usize] = false;
            for &i in &self.tris[f as usize] {
                self.vf[i as usize].retain(|&g| g != f);
            }
        }
        self.faces_alive -= shared.len();
        let moved = std::mem::take(&mut self.vf[r as usize]);
        for &f in &moved {
            for i in self.tris[f as usize].iter_mut() {
                if *i == r {
                    *i = k;
                }
            }
        }
        self.vf[k as usize].extend_from_slice(&moved);
        self.vf[k as usize].sort_unstable();
        self.pos[k as usize] = p;
        let qr = self.quadric[r as usize];
        add_q(&mut self.quadric[k as usize], &qr);
        self.boundary[k as usize] |= self.boundary[r as usize];
        self.dead[r as usize] = true;
        self.version[k as usize] += 1;
        let mut nb = std::mem::take(&mut self.nb);
        self.neighbours(k, &mut nb);
        for &x in &nb {
            self.push(k, x);
        }
        self.nb = nb;
    }
}

//! The grid a proxy is made on (see `proxy`) and what carries values between it and the full
//! mesh: trilinear interpolation between cell centres ([`Reduction::transfer`]) and a suspect
//! seen through the same cells ([`Reduction::cell_means`]).

use crate::numeric::vec3::{cross, norm, sub};
use std::collections::{HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};

/// A cell with no proxy vertex (all its triangles collapsed).
pub(super) const NO_VERTEX: u32 = u32::MAX;

/// A key of a grid cell: 21 bits per axis, offset so cells just outside the box still fit.
pub(super) type CellKey = u64;
const AXIS_BITS: u32 = 21;
const AXIS_OFFSET: i64 = 1 << 19;

/// Multiplicative hashing of cell keys: std's SipHash spent most of a 10 M-vertex reduction on
/// keys that are already well spread integers.
#[derive(Default)]
pub(super) struct CellHasher(u64);

impl Hasher for CellHasher {
    fn finish(&self) -> u64 {
        // The table indexes by the low bits, which a product alone leaves depending on the
        // key's low bits only (one axis): fold the high bits down.
        let h = self.0 ^ (self.0 >> 32);
        h.wrapping_mul(0xd6e8_feb8_6659_fd93) ^ (h >> 29)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }
    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }
}

pub(super) type CellMap<V> = HashMap<CellKey, V, BuildHasherDefault<CellHasher>>;
pub(super) type CellSet = HashSet<CellKey, BuildHasherDefault<CellHasher>>;

/// Index of the neighbour at offset (dx, dy, dz) ∈ {−1, 0, 1}³ in a cell's neighbour row.
pub(super) fn slot(dx: i64, dy: i64, dz: i64) -> usize {
    ((dx + 1) * 9 + (dy + 1) * 3 + (dz + 1)) as usize
}

/// The grid of a reduced mesh and what carries values between it and the full mesh.
#[derive(Debug, Clone)]
pub struct Reduction {
    pub(super) origin: [f64; 3],
    pub(super) cell: f64,
    /// Occupied cells' keys, sorted: cell `c` is `keys[c]`.
    pub(super) keys: Vec<CellKey>,
    /// Each occupied cell's 27 neighbours (itself in the middle), `u32::MAX` where unoccupied.
    pub(super) neighbours: Vec<[u32; 27]>,
    /// Each occupied cell's proxy vertex, or [`NO_VERTEX`] when none of its triangles was
    /// kept (it still carries values through its neighbours).
    pub(super) cell_vertex: Vec<u32>,
    /// The full mesh's referenced vertices in each proxy vertex's cell.
    pub(super) counts: Vec<u32>,
    /// Each raw vertex's cell, or `u32::MAX` when unreferenced.
    pub(super) raw_cell: Vec<u32>,
    /// The full mesh's referenced vertices and surface area.
    pub(super) raw_vertices: usize,
    pub(super) raw_area: f64,
}

pub(super) fn triangle_area(p: &[[f64; 3]], t: [u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| p[i as usize]);
    0.5 * norm(cross(sub(b, a), sub(c, a)))
}

/// Cell coordinates of a point, or `None` outside the keys' range.
pub(super) fn cell_of(origin: [f64; 3], cell: f64, p: [f64; 3]) -> Option<[i64; 3]> {
    let mut c = [0i64; 3];
    for k in 0..3 {
        let u = ((p[k] - origin[k]) / cell).floor();
        if !(u >= -(AXIS_OFFSET as f64) && u < AXIS_OFFSET as f64) {
            return None;
        }
        c[k] = u as i64;
    }
    Some(c)
}

pub(super) fn key_of(c: [i64; 3]) -> CellKey {
    let [x, y, z] = c.map(|v| (v + AXIS_OFFSET) as u64);
    (x << (2 * AXIS_BITS)) | (y << AXIS_BITS) | z
}

pub(super) fn coords_of(key: CellKey) -> [i64; 3] {
    let mask = (1u64 << AXIS_BITS) - 1;
    [key >> (2 * AXIS_BITS), (key >> AXIS_BITS) & mask, key & mask].map(|v| v as i64 - AXIS_OFFSET)
}

impl Reduction {
    /// Side of the grid's cells.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    /// Referenced vertices of the full mesh.
    pub fn full_vertex_count(&self) -> usize {
        self.raw_vertices
    }

    /// Carries the proxy's change from `before` to `after` (one position per proxy vertex) to
    /// every raw vertex of the full mesh at `raw_positions`: each moves by the trilinear blend of
    /// the changes of the eight cell centres around it, over the occupied ones. Returns the
    /// moves (zero for unreferenced vertices), which are continuous across cells, so seams and
    /// duplicates of one position move alike.
    pub fn transfer(&self, raw_positions: &[[f64; 3]], before: &[[f64; 3]], after: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let mut moves = vec![[0.0; 3]; raw_positions.len()];
        self.transfer_into(raw_positions, before, after, &mut moves, |_, m| m);
        moves
    }

    /// [`Reduction::transfer`] writing `out[i] = put(raw_positions[i], move)` for every raw
    /// vertex, so the moved mesh needs no second array of moves.
    pub fn transfer_into(
        &self,
        raw_positions: &[[f64; 3]],
        before: &[[f64; 3]],
        after: &[[f64; 3]],
        out: &mut [[f64; 3]],
        put: impl Fn([f64; 3], [f64; 3]) -> [f64; 3],
    ) {
        let change: Vec<[f64; 3]> = self
            .cell_vertex
            .iter()
            .map(|&v| if v == NO_VERTEX { [0.0; 3] } else { sub(after[v as usize], before[v as usize]) })
            .collect();
        let moves = raw_positions.iter().zip(&self.raw_cell).map(|(p, &c)| {
            if c == u32::MAX {
                return [0.0; 3];
            }
            let [cx, cy, cz] = coords_of(self.keys[c as usize]);
            // Position in the cell in [0, 1) per axis; the centres around it are the cell's
            // own and the nearer neighbour's.
            let f = [0, 1, 2].map(|k| (p[k] - self.origin[k]) / self.cell - [cx, cy, cz][k] as f64);
            let low = f.map(|x| if x < 0.5 { -1i64 } else { 0 });
            let high_weight = [0, 1, 2].map(|k| (f[k] - 0.5 - low[k] as f64).clamp(0.0, 1.0));
            let row = &self.neighbours[c as usize];
            let mut sum = [0.0; 3];
            let mut weight = 0.0;
            for corner in 0..8 {
                let bit = |k: usize| (corner >> k) & 1;
                let mut w = 1.0;
                let mut d = [0i64; 3];
                for k in 0..3 {
                    d[k] = low[k] + bit(k) as i64;
                    w *= if bit(k) == 1 { high_weight[k] } else { 1.0 - high_weight[k] };
                }
                let n = row[slot(d[0], d[1], d[2])];
                if w == 0.0 || n == u32::MAX || self.cell_vertex[n as usize] == NO_VERTEX {
                    continue;
                }
                weight += w;
                for k in 0..3 {
                    sum[k] += w * change[n as usize][k];
                }
            }
            if weight > 0.0 {
                sum.map(|s| s / weight)
            } else {
                [0.0; 3]
            }
        });
        for ((o, p), m) in out.iter_mut().zip(raw_positions).zip(moves) {
            *o = put(*p, m);
        }
    }

    /// A suspect (its positions already in the full mesh's frame, and its triangles) seen at
    /// the proxy's vertices: the mean of its referenced vertices in each proxy vertex's cell,
    /// and whether that mean stands for the cell. A cell holding under a third of the suspect
    /// vertices its share of the full mesh's would get at the suspect's density is not (a crop
    /// border or a hole passes through it) and keeps the proxy's own position.
    ///
    /// `into_frame` maps each suspect position into the full mesh's frame (the registration's
    /// similarity), applied on the fly so no moved copy of a big suspect is made.
    pub fn cell_means(
        &self,
        proxy: &[[f64; 3]],
        positions: &[[f64; 3]],
        triangles: &[[u32; 3]],
        into_frame: impl Fn([f64; 3]) -> [f64; 3],
    ) -> (Vec<[f64; 3]>, Vec<bool>) {
        let index: CellMap<u32> =
            self.keys.iter().zip(&self.cell_vertex).filter(|(_, &v)| v != NO_VERTEX).map(|(&k, &v)| (k, v)).collect();
        let mut used = vec![false; positions.len()];
        for t in triangles {
            for &i in t {
                if let Some(u) = used.get_mut(i as usize) {
                    *u = true;
                }
            }
        }
        let n = proxy.len();
        let mut sums = vec![[0.0f64; 3]; n];
        let mut counts = vec![0u32; n];
        let mut total = 0usize;
        for (p, _) in positions.iter().zip(&used).filter(|(_, &u)| u) {
            total += 1;
            let p = into_frame(*p);
            let Some(c) = cell_of(self.origin, self.cell, p) else { continue };
            if let Some(&v) = index.get(&key_of(c)) {
                for k in 0..3 {
                    sums[v as usize][k] += p[k];
                }
                counts[v as usize] += 1;
            }
        }
        let area: f64 = triangles
            .iter()
            .filter(|t| t.iter().all(|&i| (i as usize) < positions.len()))
            .map(|&t| {
                let [a, b, c] = t.map(|i| into_frame(positions[i as usize]));
                0.5 * norm(cross(sub(b, a), sub(c, a)))
            })
            .sum();
        // Suspect vertices per full-mesh vertex at equal area.
        let density = if area > 0.0 { (total as f64 / area) / (self.raw_vertices as f64 / self.raw_area) } else { 0.0 };
        let mut found = vec![false; n];
        let mut means = proxy.to_vec();
        for v in 0..n {
            let expected = f64::from(self.counts[v]) * density;
            if counts[v] > 0 && f64::from(counts[v]) >= expected / 3.0 {
                found[v] = true;
                means[v] = sums[v].map(|s| s / f64::from(counts[v]));
            }
        }
        (means, found)
    }
}

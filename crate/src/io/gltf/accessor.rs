//! glTF accessors: where each element of an accessor lives (buffer view, byte offset, byte
//! stride, sparse substitution), every bound checked against the bytes present before anything
//! is allocated, and reading or writing one element in its component type (normalized or not).

use super::container::BufferData;
use super::schema::Root;
use crate::error::{MeshmarkError, Result};

/// A component type (glTF `componentType`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Comp {
    I8,
    U8,
    I16,
    U16,
    U32,
    F32,
}

impl Comp {
    pub fn from_code(code: u32) -> Option<Comp> {
        Some(match code {
            5120 => Comp::I8,
            5121 => Comp::U8,
            5122 => Comp::I16,
            5123 => Comp::U16,
            5125 => Comp::U32,
            5126 => Comp::F32,
            _ => return None,
        })
    }

    pub fn size(self) -> usize {
        match self {
            Comp::I8 | Comp::U8 => 1,
            Comp::I16 | Comp::U16 => 2,
            Comp::U32 | Comp::F32 => 4,
        }
    }

    /// Bits of an integer type (for messages); 32 for float.
    pub fn bits(self) -> u32 {
        self.size() as u32 * 8
    }

    /// The stored value, not normalized.
    #[inline]
    pub fn read(self, b: &[u8]) -> f64 {
        match self {
            Comp::I8 => b[0] as i8 as f64,
            Comp::U8 => b[0] as f64,
            Comp::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
            Comp::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
            Comp::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
            Comp::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        }
    }

    /// Stores `raw` (already rounded for integer types; saturating).
    pub fn write(self, raw: f64, out: &mut [u8]) {
        match self {
            Comp::I8 => out[0] = raw as i8 as u8,
            Comp::U8 => out[0] = raw as u8,
            Comp::I16 => out[..2].copy_from_slice(&(raw as i16).to_le_bytes()),
            Comp::U16 => out[..2].copy_from_slice(&(raw as u16).to_le_bytes()),
            Comp::U32 => out[..4].copy_from_slice(&(raw as u32).to_le_bytes()),
            Comp::F32 => out[..4].copy_from_slice(&(raw as f32).to_le_bytes()),
        }
    }

    /// The divisor of normalized integers (glTF 2.0, "Animations"/"Accessors": c / (2^(b-1)-1)).
    fn norm_scale(self) -> f64 {
        match self {
            Comp::I8 => 127.0,
            Comp::U8 => 255.0,
            Comp::I16 => 32767.0,
            Comp::U16 => 65535.0,
            Comp::U32 => u32::MAX as f64,
            Comp::F32 => 1.0,
        }
    }

    /// The value an element means, from what is stored.
    #[inline]
    pub fn decode(self, raw: f64, normalized: bool) -> f64 {
        if normalized && self != Comp::F32 {
            (raw / self.norm_scale()).max(-1.0)
        } else {
            raw
        }
    }

    /// What to store for `value`: rounded to the type's grid and clamped to its range for integers.
    pub fn encode(self, value: f64, normalized: bool) -> f64 {
        let (lo, hi): (f64, f64) = match self {
            Comp::I8 => (-128.0, 127.0),
            Comp::U8 => (0.0, 255.0),
            Comp::I16 => (-32768.0, 32767.0),
            Comp::U16 => (0.0, 65535.0),
            Comp::U32 => (0.0, u32::MAX as f64),
            Comp::F32 => return value,
        };
        let scaled = if normalized { value * self.norm_scale() } else { value };
        scaled.round().clamp(if normalized { lo.max(-self.norm_scale()) } else { lo }, hi)
    }
}

/// Where an accessor's elements are, checked against the buffers.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    pub comp: Comp,
    pub normalized: bool,
    pub count: usize,
    /// (buffer, byte offset of element 0, stride) of the base data; `None`: zeros.
    pub base: Option<(usize, usize, usize)>,
    /// Sparse substitutions, sorted by element: (element, buffer, byte offset of its value).
    pub sparse: Vec<(u32, usize, usize)>,
    /// Where the sparse indices are: (buffer, first byte, byte length).
    pub sparse_indices: Option<(usize, usize, usize)>,
}

fn acc_err(index: usize, detail: impl std::fmt::Display) -> MeshmarkError {
    super::err(super::FORMAT_GLTF, format!("accessor {index}: {detail}"))
}

fn components_of(kind: &str) -> Option<usize> {
    Some(match kind {
        "SCALAR" => 1,
        "VEC2" => 2,
        "VEC3" => 3,
        "VEC4" | "MAT2" => 4,
        "MAT3" => 9,
        "MAT4" => 16,
        _ => return None,
    })
}

/// The byte range `[offset, offset + len)` of buffer view `view`, checked, and its stride.
fn view_range(
    root: &Root,
    view: u64,
    buffers: &[Option<BufferData>],
    what: &str,
) -> Result<(usize, usize, usize, Option<u64>)> {
    let v = root.buffer_views.get(view as usize).ok_or_else(|| {
        super::err(super::FORMAT_GLTF, format!("{what} refers to buffer view {view}, which does not exist"))
    })?;
    let data = buffers.get(v.buffer as usize).and_then(|b| b.as_ref()).ok_or_else(|| {
        super::err(
            super::FORMAT_GLTF,
            format!("buffer view {view} refers to buffer {}, which does not exist", v.buffer),
        )
    })?;
    let end = v.byte_offset.checked_add(v.byte_length);
    if end.is_none_or(|e| e > data.bytes.len() as u64) {
        return Err(super::err(
            super::FORMAT_GLTF,
            format!(
                "buffer view {view} (bytes {}..{}) runs past the end of buffer {} ({} bytes)",
                v.byte_offset,
                v.byte_offset.saturating_add(v.byte_length),
                v.buffer,
                data.bytes.len()
            ),
        ));
    }
    Ok((v.buffer as usize, v.byte_offset as usize, v.byte_length as usize, v.byte_stride))
}

/// Resolves accessor `index`. `want` is the element type required ("VEC3", "SCALAR").
pub(crate) fn layout(root: &Root, index: usize, buffers: &[Option<BufferData>], want: &str) -> Result<Layout> {
    let a = root.accessors.get(index).ok_or_else(|| acc_err(index, "does not exist"))?;
    let comp = Comp::from_code(a.component_type)
        .ok_or_else(|| acc_err(index, format!("unknown componentType {}", a.component_type)))?;
    let components = components_of(&a.kind).ok_or_else(|| acc_err(index, format!("unknown type '{}'", a.kind)))?;
    if a.kind != want {
        return Err(acc_err(index, format!("is {} where {want} is required", a.kind)));
    }
    let elem = comp.size() * components;
    let count = a.count as usize;
    if a.count > u32::MAX as u64 {
        return Err(MeshmarkError::CountTooLarge {
            format: super::FORMAT_GLTF,
            what: "accessor elements",
            declared: a.count,
            possible: u32::MAX as u64,
        });
    }
    let base = match a.buffer_view {
        Some(view) => {
            let (buffer, off, len, stride) = view_range(root, view, buffers, &format!("accessor {index}"))?;
            let stride = stride.unwrap_or(elem as u64);
            if stride < elem as u64 {
                return Err(acc_err(index, format!("byteStride {stride} does not fit elements of {elem} bytes")));
            }
            // Every element must lie inside the view; u128 so no count can overflow.
            let need = if count == 0 {
                0
            } else {
                a.byte_offset as u128 + (count as u128 - 1) * stride as u128 + elem as u128
            };
            if need > len as u128 {
                let possible = if (len as u64) < a.byte_offset + elem as u64 {
                    0
                } else {
                    (len as u64 - a.byte_offset - elem as u64) / stride + 1
                };
                return Err(MeshmarkError::CountTooLarge {
                    format: super::FORMAT_GLTF,
                    what: "accessor elements",
                    declared: a.count,
                    possible,
                });
            }
            Some((buffer, off + a.byte_offset as usize, stride as usize))
        }
        None => None,
    };
    let mut sparse = Vec::new();
    let mut sparse_indices = None;
    if let Some(s) = &a.sparse {
        if s.count > a.count {
            return Err(acc_err(index, format!("sparse count {} exceeds the accessor's count {}", s.count, a.count)));
        }
        let icomp = Comp::from_code(s.indices.component_type)
            .filter(|c| matches!(c, Comp::U8 | Comp::U16 | Comp::U32))
            .ok_or_else(|| acc_err(index, "sparse indices must be unsigned integers"))?;
        let n = s.count as usize;
        let (ib, ioff, ilen, _) =
            view_range(root, s.indices.buffer_view, buffers, &format!("accessor {index} sparse indices"))?;
        let (vb, voff, vlen, _) =
            view_range(root, s.values.buffer_view, buffers, &format!("accessor {index} sparse values"))?;
        if s.indices.byte_offset as u128 + n as u128 * icomp.size() as u128 > ilen as u128
            || s.values.byte_offset as u128 + n as u128 * elem as u128 > vlen as u128
        {
            return Err(acc_err(index, format!("{n} sparse entries do not fit their buffer views")));
        }
        let ibytes = &buffers[ib].as_ref().unwrap().bytes;
        let istart = ioff + s.indices.byte_offset as usize;
        sparse_indices = Some((ib, istart, n * icomp.size()));
        let vstart = voff + s.values.byte_offset as usize;
        sparse.reserve(n);
        for k in 0..n {
            let e = icomp.read(&ibytes[istart + k * icomp.size()..]) as u64;
            if e >= a.count {
                return Err(acc_err(index, format!("sparse index {e} is out of range (count {})", a.count)));
            }
            sparse.push((e as u32, vb, vstart + k * elem));
        }
        // Stable: a repeated index keeps its last value, as a reader applying them in order would.
        sparse.sort_by_key(|s| s.0);
        let mut dedup: Vec<(u32, usize, usize)> = Vec::with_capacity(sparse.len());
        for s in sparse {
            match dedup.last_mut() {
                Some(l) if l.0 == s.0 => *l = s,
                _ => dedup.push(s),
            }
        }
        sparse = dedup;
    }
    Ok(Layout { comp, normalized: a.normalized, count, base, sparse, sparse_indices })
}

impl Layout {
    /// Byte ranges of everything this accessor reads except its element values: the sparse
    /// indices (buffer, start, length).
    pub fn index_bytes(&self) -> impl Iterator<Item = (usize, usize, usize)> + '_ {
        self.sparse_indices.into_iter()
    }

    /// (buffer, byte offset) of element `i`'s first component, or `None` when it is implicit zero.
    #[inline]
    pub fn location(&self, i: usize) -> Option<(usize, usize)> {
        if !self.sparse.is_empty() {
            if let Ok(k) = self.sparse.binary_search_by_key(&(i as u32), |s| s.0) {
                return Some((self.sparse[k].1, self.sparse[k].2));
            }
        }
        self.base.map(|(b, off, stride)| (b, off + i * stride))
    }

    /// Component `c` of element `i` as stored (not normalized).
    #[inline]
    pub fn raw(&self, buffers: &[Option<BufferData>], i: usize, c: usize) -> f64 {
        match self.location(i) {
            Some((b, off)) => {
                let at = off + c * self.comp.size();
                self.comp.read(&buffers[b].as_ref().unwrap().bytes[at..])
            }
            None => 0.0,
        }
    }

    /// Element `i` of a VEC3 accessor, as the values it means.
    #[inline]
    pub fn vec3(&self, buffers: &[Option<BufferData>], i: usize) -> [f64; 3] {
        [0, 1, 2].map(|c| self.comp.decode(self.raw(buffers, i, c), self.normalized))
    }
}

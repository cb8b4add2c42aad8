//! The ZIP container of a 3MF package: reads the central directory (zip64 included) with every
//! offset and size checked against the file, inflates one entry under a size cap, and splices new
//! data into chosen entries while every other byte of the archive (other entries' headers and
//! data, comments, extra fields, the order of records) is copied unchanged.
//!
//! Why not the `zip` crate: its writer re-creates each entry's local header when it copies one,
//! so the untouched entries would not stay byte-identical; the splice needs the raw record
//! layout anyway, which is all this module reads.

use super::{err, Result};

const LOCAL_SIG: u32 = 0x0403_4b50;
const CENTRAL_SIG: u32 = 0x0201_4b50;
const EOCD_SIG: u32 = 0x0605_4b50;
const ZIP64_EOCD_SIG: u32 = 0x0606_4b50;
const ZIP64_LOCATOR_SIG: u32 = 0x0706_4b50;
const DESCRIPTOR_SIG: u32 = 0x0807_4b50;
const ZIP64_EXTRA: u16 = 0x0001;

/// The largest entry this reader inflates (the model part of a very dense print is a few
/// hundred MB of XML; more than this would not fit the core's 4 GB of wasm memory anyway).
pub(crate) const MAX_ENTRY: u64 = 1 << 30;
/// Deflate cannot expand more than 1032:1; a declared size beyond that is a lie (or a bomb).
const MAX_RATIO: u64 = 1032;

/// Where a 32-bit size or offset field lives: in the fixed header, or as 8 bytes of the zip64
/// extra field when the fixed field holds 0xFFFFFFFF.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Field {
    Fixed(usize),
    Wide(usize),
}

/// One archive member, with the positions of every field a splice may patch.
#[derive(Debug, Clone)]
pub(crate) struct Entry {
    /// The member's name as stored (3MF part names have no leading slash here).
    pub name: String,
    /// 0 stored, 8 deflated.
    pub method: u16,
    flags: u16,
    crc: u32,
    compressed: u64,
    size: u64,
    /// Offset of the local header.
    local: u64,
    /// Offset of the data, just after the local header, its name and extra field.
    data: u64,
    /// Offset of the central directory record.
    central: usize,
    central_sizes: [Field; 2],
    central_offset: Field,
    local_sizes: [Field; 2],
}

#[cfg(test)]
impl Entry {
    /// The bytes of the local header and data.
    pub fn local_range(&self) -> std::ops::Range<usize> {
        self.local as usize..(self.data + self.compressed) as usize
    }

    /// The bytes of the central directory record.
    pub fn central_range(&self, b: &[u8]) -> std::ops::Range<usize> {
        let r = self.central;
        let len = |o: usize| u16_at(b, r + o).unwrap_or(0) as usize;
        r..r + 46 + len(28) + len(30) + len(32)
    }

    /// Where, relative to the central record, its local-header offset is (4 or 8 bytes).
    pub fn offset_field(&self) -> std::ops::Range<usize> {
        match self.central_offset {
            Field::Fixed(rel) => rel..rel + 4,
            Field::Wide(abs) => abs - self.central..abs - self.central + 8,
        }
    }
}

/// A parsed archive over the file's bytes.
#[derive(Debug, Clone)]
pub(crate) struct Archive {
    /// Members in central-directory order.
    pub entries: Vec<Entry>,
    cd_start: u64,
    eocd: usize,
    zip64: Option<(usize, usize)>,
}

fn u16_at(b: &[u8], at: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(at..at.checked_add(2)?)?.try_into().ok()?))
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at.checked_add(4)?)?.try_into().ok()?))
}

fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at.checked_add(8)?)?.try_into().ok()?))
}

fn truncated(what: &str) -> super::MeshmarkError {
    err(format!("the ZIP container is truncated or corrupt ({what})"))
}

/// The zip64 extra field's 8-byte values, in order, for the fixed fields that hold 0xFFFFFFFF.
/// Returns the offset (in `b`) of each value taken.
fn zip64_fields(b: &[u8], extra: usize, extra_len: usize, wanted: usize) -> Result<Vec<usize>> {
    let end = extra + extra_len;
    let mut at = extra;
    while at + 4 <= end {
        let id = u16_at(b, at).ok_or_else(|| truncated("extra field"))?;
        let len = u16_at(b, at + 2).ok_or_else(|| truncated("extra field"))? as usize;
        if at + 4 + len > end {
            return Err(truncated("extra field longer than its record"));
        }
        if id == ZIP64_EXTRA {
            if len < 8 * wanted {
                return Err(truncated("zip64 extra field too short"));
            }
            return Ok((0..wanted).map(|k| at + 4 + 8 * k).collect());
        }
        at += 4 + len;
    }
    if wanted > 0 {
        return Err(truncated("a size of 0xFFFFFFFF without a zip64 extra field"));
    }
    Ok(Vec::new())
}

impl Archive {
    /// Reads the central directory. Every record must lie inside the file, every local header
    /// must match its central record, and no two members' data may overlap (the trick that lets
    /// a small archive claim terabytes).
    pub fn read(b: &[u8]) -> Result<Archive> {
        if !b.starts_with(&LOCAL_SIG.to_le_bytes()) {
            return Err(err("it is not a ZIP archive (a 3MF file is one; the first bytes are not 'PK\\x03\\x04')"));
        }
        let eocd = find_eocd(b)?;
        let count16 = u16_at(b, eocd + 10).ok_or_else(|| truncated("end record"))?;
        let cd_size32 = u32_at(b, eocd + 12).ok_or_else(|| truncated("end record"))?;
        let cd_start32 = u32_at(b, eocd + 16).ok_or_else(|| truncated("end record"))?;
        let (mut count, mut cd_size, mut cd_start) = (count16 as u64, cd_size32 as u64, cd_start32 as u64);
        let mut zip64 = None;
        if eocd >= 20 && u32_at(b, eocd - 20) == Some(ZIP64_LOCATOR_SIG) {
            let loc = eocd - 20;
            let rec = u64_at(b, loc + 8).ok_or_else(|| truncated("zip64 locator"))?;
            let rec = usize::try_from(rec)
                .ok()
                .filter(|&r| r + 56 <= loc)
                .ok_or_else(|| truncated("zip64 end record offset"))?;
            if u32_at(b, rec) != Some(ZIP64_EOCD_SIG) {
                return Err(truncated("zip64 end record signature"));
            }
            count = u64_at(b, rec + 32).ok_or_else(|| truncated("zip64 end record"))?;
            cd_size = u64_at(b, rec + 40).ok_or_else(|| truncated("zip64 end record"))?;
            cd_start = u64_at(b, rec + 48).ok_or_else(|| truncated("zip64 end record"))?;
            zip64 = Some((rec, loc));
        }
        let cd_end = cd_start.checked_add(cd_size).ok_or_else(|| truncated("central directory size"))?;
        let limit = zip64.map_or(eocd, |(rec, _)| rec) as u64;
        if cd_end > limit {
            return Err(truncated("central directory past its end record"));
        }
        // A central record is at least 46 bytes: a count the directory cannot hold is refused
        // before anything is allocated for it.
        if count > cd_size / 46 {
            return Err(err(format!(
                "the ZIP end record declares {count} entries but its central directory can hold at most {}",
                cd_size / 46
            )));
        }
        let mut entries = Vec::with_capacity(count as usize);
        let mut at = cd_start as usize;
        for _ in 0..count {
            entries.push(read_central(b, &mut at, cd_end as usize, cd_start)?);
        }
        let mut spans: Vec<(u64, u64, usize)> =
            entries.iter().enumerate().map(|(i, e)| (e.local, e.data + e.compressed, i)).collect();
        spans.sort_unstable();
        for w in spans.windows(2) {
            if w[1].0 < w[0].1 {
                return Err(err(format!(
                    "ZIP entries '{}' and '{}' overlap (a zip bomb's trick); refused",
                    entries[w[0].2].name, entries[w[1].2].name
                )));
            }
        }
        Ok(Archive { entries, cd_start, eocd, zip64 })
    }

    /// The member named `name` (exact, then ASCII case-insensitive: OPC part names are).
    pub fn find(&self, name: &str) -> Option<usize> {
        self.entries
            .iter()
            .position(|e| e.name == name)
            .or_else(|| self.entries.iter().position(|e| e.name.eq_ignore_ascii_case(name)))
    }

    /// The uncompressed bytes of entry `i`, at most [`MAX_ENTRY`]; the CRC and size must match.
    pub fn inflate(&self, b: &[u8], i: usize) -> Result<Vec<u8>> {
        let e = &self.entries[i];
        if e.flags & 1 != 0 {
            return Err(err(format!("the part '{}' is encrypted", e.name)));
        }
        if e.size > MAX_ENTRY {
            return Err(err(format!(
                "the part '{}' declares {} bytes uncompressed, more than meshmark reads ({} MB)",
                e.name,
                e.size,
                MAX_ENTRY >> 20
            )));
        }
        let raw = &b[e.data as usize..(e.data + e.compressed) as usize];
        let out = match e.method {
            0 => {
                if e.size != e.compressed {
                    return Err(err(format!("the stored part '{}' has two different sizes", e.name)));
                }
                raw.to_vec()
            }
            8 => {
                if e.size > e.compressed.saturating_mul(MAX_RATIO) + 1024 {
                    return Err(err(format!(
                        "the part '{}' claims {} bytes from {} compressed, more than deflate can expand (a zip bomb?)",
                        e.name, e.size, e.compressed
                    )));
                }
                miniz_oxide::inflate::decompress_to_vec_with_limit(raw, e.size as usize).map_err(|f| {
                    if f.status == miniz_oxide::inflate::TINFLStatus::HasMoreOutput {
                        err(format!("the part '{}' inflates to more than the {} bytes its header says", e.name, e.size))
                    } else {
                        err(format!("the part '{}' is not valid deflate data ({:?})", e.name, f.status))
                    }
                })?
            }
            m => {
                return Err(err(format!(
                    "the part '{}' uses ZIP compression method {m}; 3MF allows stored or deflate",
                    e.name
                )))
            }
        };
        if out.len() as u64 != e.size {
            return Err(err(format!(
                "the part '{}' inflates to {} bytes, its header says {}",
                e.name,
                out.len(),
                e.size
            )));
        }
        if crc32(&out) != e.crc {
            return Err(err(format!("the part '{}' fails its CRC check (corrupt data)", e.name)));
        }
        Ok(out)
    }

    /// The archive with each `(entry, new uncompressed bytes)` replaced, compressed with the
    /// entry's own method; every other byte is the input's, offsets after a changed entry moved.
    pub fn splice(&self, b: &[u8], changes: &[(usize, Vec<u8>)]) -> Result<Vec<u8>> {
        let mut order: Vec<&(usize, Vec<u8>)> = changes.iter().collect();
        order.sort_by_key(|(i, _)| self.entries[*i].local);
        let mut out = Vec::with_capacity(b.len() + b.len() / 8);
        // (old local offset of a changed entry, size change it brings), for moving offsets.
        let mut shifts: Vec<(u64, i64)> = Vec::new();
        let mut new_fields: Vec<(usize, u32, u64, u64)> = Vec::new(); // entry, crc, csize, size
        let mut copied = 0usize;
        for (i, data) in order {
            let e = &self.entries[*i];
            let packed = match e.method {
                0 => data.clone(),
                8 => miniz_oxide::deflate::compress_to_vec(data, 6),
                m => return Err(err(format!("the part '{}' uses ZIP compression method {m}", e.name))),
            };
            let crc = crc32(data);
            let (csize, size) = (packed.len() as u64, data.len() as u64);
            let wide = matches!(e.local_sizes[0], Field::Wide(_)) || matches!(e.central_sizes[0], Field::Wide(_));
            if !wide && (csize > u32::MAX as u64 || size > u32::MAX as u64) {
                return Err(err(format!("the rewritten part '{}' needs zip64 sizes its headers lack", e.name)));
            }
            let local = e.local as usize;
            out.extend_from_slice(&b[copied..local]);
            let header_at = out.len();
            out.extend_from_slice(&b[local..e.data as usize]);
            if e.flags & 8 == 0 {
                patch_u32(&mut out, header_at + 14, crc);
                patch_size(&mut out, header_at, e.local_sizes[1], csize);
                patch_size(&mut out, header_at, e.local_sizes[0], size);
            }
            out.extend_from_slice(&packed);
            let mut next = (e.data + e.compressed) as usize;
            if e.flags & 8 != 0 {
                next = self.copy_descriptor(b, e, next, &mut out, crc, csize, size)?;
            }
            copied = next;
            let delta = (out.len() as i64 - header_at as i64) - (next as i64 - local as i64);
            shifts.push((e.local, delta));
            new_fields.push((*i, crc, csize, size));
        }
        let moved = |offset: u64| -> u64 {
            let d: i64 = shifts.iter().filter(|(at, _)| *at < offset).map(|(_, d)| d).sum();
            (offset as i64 + d) as u64
        };
        out.extend_from_slice(&b[copied..self.cd_start as usize]);
        let cd_new = out.len() as u64;
        let cd_base = out.len();
        out.extend_from_slice(&b[self.cd_start as usize..]);
        let rebase = |at: usize| cd_base + (at - self.cd_start as usize);
        for (k, e) in self.entries.iter().enumerate() {
            let rec = rebase(e.central);
            if let Some(&(_, crc, csize, size)) = new_fields.iter().find(|f| f.0 == k) {
                patch_u32(&mut out, rec + 16, crc);
                patch_field(&mut out, rec, e.central_sizes[1], csize, rebase);
                patch_field(&mut out, rec, e.central_sizes[0], size, rebase);
            }
            let new_local = moved(e.local);
            if new_local != e.local {
                if new_local > u32::MAX as u64 && matches!(e.central_offset, Field::Fixed(_)) {
                    return Err(err("the rewritten archive needs zip64 offsets its headers lack"));
                }
                patch_field(&mut out, rec, e.central_offset, new_local, rebase);
            }
        }
        let eocd = rebase(self.eocd);
        if let Some((rec, loc)) = self.zip64 {
            let (rec, loc) = (rebase(rec), rebase(loc));
            patch_u64(&mut out, rec + 48, cd_new);
            patch_u64(&mut out, loc + 8, rec as u64);
        }
        if u32_at(&out, eocd + 16) != Some(u32::MAX) {
            if cd_new > u32::MAX as u64 {
                return Err(err("the rewritten archive needs a zip64 end record it lacks"));
            }
            patch_u32(&mut out, eocd + 16, cd_new as u32);
        }
        Ok(out)
    }

    /// Copies the data descriptor after entry `e`'s data with new values; returns where the
    /// input continues.
    #[allow(clippy::too_many_arguments)]
    fn copy_descriptor(
        &self,
        b: &[u8],
        e: &Entry,
        at: usize,
        out: &mut Vec<u8>,
        crc: u32,
        csize: u64,
        size: u64,
    ) -> Result<usize> {
        let signed = u32_at(b, at) == Some(DESCRIPTOR_SIG);
        let wide = matches!(e.local_sizes[0], Field::Wide(_));
        let len = if signed { 4 } else { 0 } + 4 + if wide { 16 } else { 8 };
        let desc = b.get(at..at + len).ok_or_else(|| truncated("data descriptor"))?;
        let start = out.len();
        out.extend_from_slice(desc);
        let f = start + if signed { 4 } else { 0 };
        patch_u32(out, f, crc);
        if wide {
            patch_u64(out, f + 4, csize);
            patch_u64(out, f + 12, size);
        } else {
            patch_u32(out, f + 4, csize as u32);
            patch_u32(out, f + 8, size as u32);
        }
        Ok(at + len)
    }
}

/// The CRC-32 of ZIP (IEEE 802.3, reflected, polynomial 0xEDB88320), one table lookup a byte.
pub(crate) fn crc32(data: &[u8]) -> u32 {
    const TABLE: [u32; 256] = {
        let mut t = [0u32; 256];
        let mut i = 0;
        while i < 256 {
            let mut c = i as u32;
            let mut k = 0;
            while k < 8 {
                c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
                k += 1;
            }
            t[i] = c;
            i += 1;
        }
        t
    };
    let mut c = !0u32;
    for &b in data {
        c = TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
    }
    !c
}

fn patch_u32(out: &mut [u8], at: usize, v: u32) {
    out[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

fn patch_u64(out: &mut [u8], at: usize, v: u64) {
    out[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

/// A local header's size field: fixed positions are relative to the header, wide ones absolute
/// in the input (the header was copied to `header_at`).
fn patch_size(out: &mut [u8], header_at: usize, f: Field, v: u64) {
    match f {
        Field::Fixed(rel) => patch_u32(out, header_at + rel, v as u32),
        Field::Wide(rel) => patch_u64(out, header_at + rel, v),
    }
}

/// A central record's field: fixed positions are relative to the record, wide ones absolute in
/// the input and moved by `rebase`.
fn patch_field(out: &mut [u8], rec: usize, f: Field, v: u64, rebase: impl Fn(usize) -> usize) {
    match f {
        Field::Fixed(rel) => patch_u32(out, rec + rel, v as u32),
        Field::Wide(abs) => patch_u64(out, rebase(abs), v),
    }
}

/// The end-of-central-directory record: searched backwards over the comment (at most 64 KiB).
fn find_eocd(b: &[u8]) -> Result<usize> {
    if b.len() < 22 {
        return Err(truncated("shorter than an end record"));
    }
    let lowest = b.len().saturating_sub(22 + 0xFFFF);
    let mut at = b.len() - 22;
    loop {
        if u32_at(b, at) == Some(EOCD_SIG) && at + 22 + u16_at(b, at + 20).unwrap_or(0) as usize == b.len() {
            return Ok(at);
        }
        if at == lowest {
            return Err(truncated("no end-of-central-directory record"));
        }
        at -= 1;
    }
}

/// One central record at `*at`, advanced past it, with its local header checked.
fn read_central(b: &[u8], at: &mut usize, cd_end: usize, cd_start: u64) -> Result<Entry> {
    let r = *at;
    if r + 46 > cd_end || u32_at(b, r) != Some(CENTRAL_SIG) {
        return Err(truncated("central directory record"));
    }
    let g16 = |o: usize| u16_at(b, r + o).unwrap_or(0);
    let g32 = |o: usize| u32_at(b, r + o).unwrap_or(0);
    let (flags, method, crc) = (g16(8), g16(10), g32(16));
    let (name_len, extra_len, comment_len) = (g16(28) as usize, g16(30) as usize, g16(32) as usize);
    let next = r + 46 + name_len + extra_len + comment_len;
    if next > cd_end {
        return Err(truncated("central directory record past the directory"));
    }
    let name = std::str::from_utf8(&b[r + 46..r + 46 + name_len])
        .map_err(|_| err("a ZIP entry name is not UTF-8 (3MF part names are)"))?
        .to_string();
    let fixed = [(24usize, g32(24)), (20, g32(20)), (42, g32(42))]; // size, csize, offset
    let wide_count = fixed.iter().filter(|f| f.1 == u32::MAX).count();
    let wide = zip64_fields(b, r + 46 + name_len, extra_len, wide_count)?;
    let mut k = 0;
    let mut field = |(rel, v): (usize, u32)| -> (Field, u64) {
        if v == u32::MAX {
            let abs = wide[k];
            k += 1;
            (Field::Wide(abs), u64_at(b, abs).unwrap_or(0))
        } else {
            (Field::Fixed(rel), v as u64)
        }
    };
    let (size_f, size) = field(fixed[0]);
    let (csize_f, compressed) = field(fixed[1]);
    let (off_f, local) = field(fixed[2]);
    let l = usize::try_from(local)
        .ok()
        .filter(|&l| (l as u64) < cd_start)
        .ok_or_else(|| err(format!("the ZIP entry '{name}' points at a local header past the central directory")))?;
    if u32_at(b, l) != Some(LOCAL_SIG) {
        return Err(err(format!("the ZIP entry '{name}' has no local header where the directory says")));
    }
    let lname = u16_at(b, l + 26).ok_or_else(|| truncated("local header"))? as usize;
    let lextra = u16_at(b, l + 28).ok_or_else(|| truncated("local header"))? as usize;
    if b.get(l + 30..l + 30 + lname) != Some(name.as_bytes()) {
        return Err(err(format!("the ZIP entry '{name}' has another name in its local header")));
    }
    let data = (l + 30 + lname + lextra) as u64;
    if data.checked_add(compressed).is_none_or(|end| end > cd_start) {
        return Err(err(format!(
            "the ZIP entry '{name}' claims {compressed} compressed bytes, past the end of the data"
        )));
    }
    // The local header's own sizes: zip64 ones sit first in its extra field.
    let lsize32 = u32_at(b, l + 22).unwrap_or(0);
    let lcsize32 = u32_at(b, l + 18).unwrap_or(0);
    let local_sizes = if lsize32 == u32::MAX || lcsize32 == u32::MAX {
        let w = zip64_fields(b, l + 30 + lname, lextra, 2)?;
        [Field::Wide(w[0] - l), Field::Wide(w[1] - l)]
    } else {
        [Field::Fixed(22), Field::Fixed(18)]
    };
    if flags & 8 == 0 {
        let get = |f: Field| match f {
            Field::Fixed(rel) => u32_at(b, l + rel).unwrap_or(0) as u64,
            Field::Wide(rel) => u64_at(b, l + rel).unwrap_or(0),
        };
        if get(local_sizes[0]) != size || get(local_sizes[1]) != compressed {
            return Err(err(format!(
                "the ZIP entry '{name}' has other sizes in its local header than in the directory"
            )));
        }
    }
    *at = next;
    Ok(Entry {
        name,
        method,
        flags,
        crc,
        compressed,
        size,
        local,
        data,
        central: r,
        central_sizes: [size_f, csize_f],
        central_offset: off_f,
        local_sizes,
    })
}

/// A new archive of `(name, bytes)` members, each deflated (level 6), dated 1980-01-01 00:00 so
/// the same members give the same bytes; for packages written from scratch.
pub(crate) fn write_new(members: &[(&str, &[u8])]) -> Vec<u8> {
    const DOS_DATE: u16 = 0x21; // 1980-01-01
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in members {
        let packed = miniz_oxide::deflate::compress_to_vec(data, 6);
        let crc = crc32(data);
        let offset = out.len() as u32;
        let fixed = |v: &mut Vec<u8>| {
            v.extend_from_slice(&20u16.to_le_bytes()); // version needed
            v.extend_from_slice(&0u16.to_le_bytes()); // flags
            v.extend_from_slice(&8u16.to_le_bytes()); // deflate
            v.extend_from_slice(&0u16.to_le_bytes()); // time
            v.extend_from_slice(&DOS_DATE.to_le_bytes());
            v.extend_from_slice(&crc.to_le_bytes());
            v.extend_from_slice(&(packed.len() as u32).to_le_bytes());
            v.extend_from_slice(&(data.len() as u32).to_le_bytes());
            v.extend_from_slice(&(name.len() as u16).to_le_bytes());
            v.extend_from_slice(&0u16.to_le_bytes()); // extra length
        };
        out.extend_from_slice(&LOCAL_SIG.to_le_bytes());
        fixed(&mut out);
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(&packed);
        central.extend_from_slice(&CENTRAL_SIG.to_le_bytes());
        central.extend_from_slice(&20u16.to_le_bytes()); // version made by
        fixed(&mut central);
        central.extend_from_slice(&[0u8; 6]); // comment length, disk, internal attributes
        central.extend_from_slice(&0u32.to_le_bytes()); // external attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let cd_start = out.len() as u32;
    out.extend_from_slice(&central);
    out.extend_from_slice(&EOCD_SIG.to_le_bytes());
    out.extend_from_slice(&[0u8; 4]); // disk numbers
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(members.len() as u16).to_le_bytes());
    out.extend_from_slice(&(central.len() as u32).to_le_bytes());
    out.extend_from_slice(&cd_start.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes()); // comment length
    out
}

//! Where a glTF's bytes live: the GLB container (header, JSON chunk, BIN chunk, any other chunk
//! kept as is), and each buffer's source (the BIN chunk, a base64 data URI in the JSON, or an
//! external file given as a sibling), with the base64 and percent-decoding this needs.

use super::{err, FORMAT_GLB};
use crate::error::{MeshmarkError, Result};
use crate::io::common::Span;

pub(crate) const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// A GLB file cut into its parts.
#[derive(Debug, Clone)]
pub(crate) struct Glb {
    /// The JSON text (trailing padding excluded).
    pub json: Span,
    /// The JSON chunk's data (padding included).
    pub json_chunk: Span,
    /// The BIN chunk's data, if there is one.
    pub bin: Option<Span>,
    /// Every chunk after the JSON chunk, as (type, data span), in file order.
    pub chunks: Vec<(u32, Span)>,
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

/// Splits a GLB file into its chunks, checking every length against the bytes present.
pub(crate) fn parse_glb(b: &[u8]) -> Result<Glb> {
    if b.len() < 12 {
        return Err(err(FORMAT_GLB, format!("truncated: {} bytes, a GLB header alone is 12", b.len())));
    }
    if &b[..4] != GLB_MAGIC {
        return Err(err(FORMAT_GLB, "wrong magic: a GLB file starts with 'glTF'"));
    }
    let version = u32_at(b, 4);
    if version != 2 {
        return Err(err(FORMAT_GLB, format!("GLB version {version}; meshmark reads glTF 2.0")));
    }
    let length = u32_at(b, 8) as usize;
    if length != b.len() {
        return Err(err(
            FORMAT_GLB,
            format!("the header says the file is {length} bytes long, but it has {} (truncated or padded)", b.len()),
        ));
    }
    let mut at = 12usize;
    let mut chunks = Vec::new();
    while at < b.len() {
        if b.len() - at < 8 {
            return Err(err(FORMAT_GLB, format!("byte offset {at}: truncated chunk header")));
        }
        let len = u32_at(b, at) as usize;
        let kind = u32_at(b, at + 4);
        let start = at + 8;
        if len > b.len() - start {
            return Err(err(
                FORMAT_GLB,
                format!(
                    "byte offset {at}: chunk of {len} bytes runs past the end of the file ({} bytes left)",
                    b.len() - start
                ),
            ));
        }
        chunks.push((kind, Span::new(start, start + len)));
        at = start + len;
    }
    let Some(&(CHUNK_JSON, json_chunk)) = chunks.first() else {
        return Err(err(FORMAT_GLB, "the first chunk is not the JSON chunk"));
    };
    let chunks: Vec<(u32, Span)> = chunks[1..].to_vec();
    // Only a BIN chunk right after the JSON chunk is the binary buffer (glTF 2.0, GLB section).
    let bin = chunks.first().filter(|c| c.0 == CHUNK_BIN).map(|c| c.1);
    let mut end = json_chunk.end;
    // Padding is spaces by the spec; some exporters pad with NULs.
    while end > json_chunk.start && matches!(b[end - 1], b' ' | 0) {
        end -= 1;
    }
    Ok(Glb { json: Span::new(json_chunk.start, end), json_chunk, bin, chunks })
}

/// Builds a GLB from `json` and the chunks that follow it (data already replaced where needed).
pub(crate) fn write_glb(json: &[u8], json_padding: Option<&[u8]>, chunks: &[(u32, &[u8])]) -> Vec<u8> {
    let pad: Vec<u8> = match json_padding {
        Some(p) => p.to_vec(),
        None => vec![b' '; (4 - json.len() % 4) % 4],
    };
    let total = 12 + 8 + json.len() + pad.len() + chunks.iter().map(|c| 8 + c.1.len()).sum::<usize>();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(GLB_MAGIC);
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&((json.len() + pad.len()) as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(json);
    out.extend_from_slice(&pad);
    for (kind, data) in chunks {
        out.extend_from_slice(&(data.len() as u32).to_le_bytes());
        out.extend_from_slice(&kind.to_le_bytes());
        out.extend_from_slice(data);
    }
    out
}

const B64: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

fn b64_value(c: u8) -> Option<u32> {
    Some(match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => return None,
    } as u32)
}

/// Decodes standard base64 (padding optional); the error names the first bad character.
pub(crate) fn base64_decode(text: &[u8]) -> std::result::Result<Vec<u8>, String> {
    let body = match text.iter().position(|&c| c == b'=') {
        Some(i) => {
            if text[i..].iter().any(|&c| c != b'=') || text.len() - i > 2 || !text.len().is_multiple_of(4) {
                return Err(format!("misplaced '=' at character {i}"));
            }
            &text[..i]
        }
        None => text,
    };
    if body.len() % 4 == 1 {
        return Err(format!("{} characters cannot be base64", text.len()));
    }
    let mut out = Vec::with_capacity(body.len() / 4 * 3 + 2);
    for (q, chunk) in body.chunks(4).enumerate() {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            let v = b64_value(c)
                .ok_or_else(|| format!("character {} ('{}') is not base64", q * 4 + k, c.escape_ascii()))?;
            acc |= v << (18 - 6 * k);
        }
        let bytes = acc.to_be_bytes();
        out.extend_from_slice(&bytes[1..chunk.len()]);
    }
    Ok(out)
}

/// Encodes standard base64, with `=` padding when `pad`.
pub(crate) fn base64_encode(bytes: &[u8], pad: bool) -> Vec<u8> {
    let mut out = Vec::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let mut acc = 0u32;
        for (k, &c) in chunk.iter().enumerate() {
            acc |= (c as u32) << (16 - 8 * k);
        }
        for k in 0..chunk.len() + 1 {
            out.push(B64[((acc >> (18 - 6 * k)) & 63) as usize]);
        }
        if pad {
            out.extend(std::iter::repeat_n(b'=', 3 - chunk.len()));
        }
    }
    out
}

/// Decodes `%XX` escapes of a relative URI into the file name it names.
pub(crate) fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() && b[i + 1].is_ascii_hexdigit() && b[i + 2].is_ascii_hexdigit() {
            let hex = |c: u8| (c as char).to_digit(16).unwrap_or(0) as u8;
            out.push(hex(b[i + 1]) * 16 + hex(b[i + 2]));
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Escapes a file name for a relative URI (RFC 3986 unreserved characters stay).
pub(crate) fn percent_encode(name: &str) -> String {
    let mut out = String::with_capacity(name.len());
    for &c in name.as_bytes() {
        if c.is_ascii_alphanumeric() || matches!(c, b'-' | b'.' | b'_' | b'~' | b'/') {
            out.push(c as char);
        } else {
            out.push_str(&format!("%{c:02X}"));
        }
    }
    out
}

/// Where a buffer's bytes came from, so a write puts them back there.
#[derive(Debug, Clone)]
pub(crate) enum Source {
    /// The GLB's BIN chunk.
    Bin,
    /// A `data:` URI; `span` is the uri string literal in the JSON (quotes included), `head` the
    /// decoded text before the base64 payload, `pad` whether the payload used `=` padding.
    DataUri { span: Span, head: String, pad: bool },
    /// An external file; `uri` as written, `span` its string literal in the JSON.
    External { uri: String, span: Span },
}

/// A buffer's bytes and origin.
#[derive(Debug, Clone)]
pub(crate) struct BufferData {
    pub bytes: Vec<u8>,
    pub source: Source,
}

/// Finds the sibling a relative `uri` names: by the exact decoded path, else by its last component.
pub(crate) fn find_sibling<'a>(uri: &str, siblings: &'a [(String, Vec<u8>)]) -> Option<&'a [u8]> {
    let path = percent_decode(uri);
    let base = |s: &str| s.rsplit(['/', '\\']).next().unwrap_or(s).to_string();
    let p = path.trim_start_matches("./");
    siblings
        .iter()
        .find(|(n, _)| n == p || n == &path)
        .or_else(|| siblings.iter().find(|(n, _)| base(n) == base(p)))
        .map(|(_, b)| b.as_slice())
}

/// Resolves buffer `index`'s bytes; `uri_span` is its uri literal in the JSON text.
pub(crate) fn load_buffer(
    index: usize,
    uri: Option<&str>,
    uri_span: Option<Span>,
    byte_length: u64,
    glb_bin: Option<&[u8]>,
    siblings: &[(String, Vec<u8>)],
    format: &'static str,
) -> Result<BufferData> {
    let (bytes, source) = match (uri, uri_span) {
        (None, _) => {
            let Some(bin) = glb_bin.filter(|_| index == 0) else {
                return Err(err(format, format!("buffer {index} has no uri and is not the GLB's BIN chunk")));
            };
            (bin.to_vec(), Source::Bin)
        }
        (Some(u), Some(span)) if u.len() >= 5 && u.as_bytes()[..5].eq_ignore_ascii_case(b"data:") => {
            let Some(comma) = u.find(',') else {
                return Err(err(format, format!("buffer {index}: data URI without a ','")));
            };
            if !u[..comma].ends_with(";base64") {
                return Err(err(format, format!("buffer {index}: data URI is not base64")));
            }
            let payload = &u.as_bytes()[comma + 1..];
            let bytes = base64_decode(payload)
                .map_err(|e| err(format, format!("buffer {index}: bad base64 in data URI: {e}")))?;
            (bytes, Source::DataUri { span, head: u[..comma + 1].to_string(), pad: payload.ends_with(b"=") })
        }
        (Some(u), Some(span)) => {
            if u.contains("://") || u.starts_with('/') {
                return Err(err(
                    format,
                    format!(
                        "buffer {index} refers to '{u}', not a relative file; meshmark reads only files given to it"
                    ),
                ));
            }
            let Some(bytes) = find_sibling(u, siblings) else {
                return Err(MeshmarkError::MissingFile { name: percent_decode(u) });
            };
            (bytes.to_vec(), Source::External { uri: u.to_string(), span })
        }
        (Some(_), None) => return Err(err(format, format!("buffer {index}: uri is not a string"))),
    };
    if (bytes.len() as u64) < byte_length {
        return Err(err(format, format!("buffer {index} declares {byte_length} bytes but holds only {}", bytes.len())));
    }
    Ok(BufferData { bytes, source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips_and_rejects_garbage() {
        for n in 0..20 {
            let data: Vec<u8> = (0..n).map(|i| (i * 37 + 11) as u8).collect();
            for pad in [true, false] {
                let t = base64_encode(&data, pad);
                assert_eq!(base64_decode(&t).unwrap(), data);
            }
        }
        assert_eq!(base64_encode(b"Man", true), b"TWFu");
        assert_eq!(base64_encode(b"Ma", true), b"TWE=");
        assert!(base64_decode(b"TW!u").unwrap_err().contains("not base64"));
        assert!(base64_decode(b"T").is_err());
        assert!(base64_decode(b"TW=u").is_err());
    }

    #[test]
    fn percent_coding() {
        assert_eq!(percent_decode("my%20file.bin"), "my file.bin");
        assert_eq!(percent_decode("bad%zz%"), "bad%zz%");
        assert_eq!(percent_encode("a b.bin"), "a%20b.bin");
    }

    #[test]
    fn glb_lengths_are_checked() {
        let good = write_glb(b"{}", None, &[(CHUNK_BIN, &[1, 2, 3, 4])]);
        let g = parse_glb(&good).unwrap();
        assert_eq!(&good[g.json.start..g.json.end], b"{}");
        assert_eq!(g.bin.map(|s| &good[s.start..s.end]), Some(&[1u8, 2, 3, 4][..]));
        let mut bad = good.clone();
        bad[20 + 4..20 + 8].copy_from_slice(&1000u32.to_le_bytes()); // BIN chunk length
        assert!(parse_glb(&bad).unwrap_err().to_string().contains("runs past the end"));
        assert!(parse_glb(&good[..good.len() - 1]).unwrap_err().to_string().contains("truncated"));
        assert!(parse_glb(b"glTF").unwrap_err().to_string().contains("truncated"));
        assert!(parse_glb(b"GLTF\x02\0\0\0\x0c\0\0\0").unwrap_err().to_string().contains("wrong magic"));
    }
}

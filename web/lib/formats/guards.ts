// Cheap structural checks run before a three.js loader sees a file: ZIP directories (sizes,
// overlap, ratio), XML (no DTD or entities, bounded nesting), binary FBX node records and 3DS
// chunks (every length and count inside the file). The loaders trust counts and allocate from
// them; these checks refuse a hostile file in milliseconds, before anything is allocated.

import { MeshmarkError } from '../errors.js';

/** Most bytes one file may expand to (inflated ZIP entries or FBX arrays, all together). */
export const MAX_EXPANDED = 1 << 30;
/** Deflate cannot expand more than 1032:1: a declared size beyond that is a lie. */
const DEFLATE_RATIO = 1032;
/** Deepest XML nesting accepted (COLLADA node hierarchies nest, but not this deep). */
export const MAX_XML_DEPTH = 256;
/** Deepest FBX node or 3DS chunk nesting accepted. */
const MAX_RECORD_DEPTH = 64;

function fail(format: string, detail: string): MeshmarkError {
  return new MeshmarkError('PARSE', `not a valid ${format} file: ${detail}`);
}

function view(bytes: Uint8Array): DataView {
  return new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
}

/** Budget for what a file expands to: the larger of 256 MiB and 64 times its size, capped. */
function expansionBudget(size: number): number {
  return Math.min(MAX_EXPANDED, Math.max(256 * 2 ** 20, 64 * size));
}

/**
 * Checks a ZIP archive's central directory before an unzipper allocates from it: every record
 * inside the file, declared sizes within deflate's ratio and, summed, within the budget, no two
 * entries' data overlapping (the trick that makes a small zip claim terabytes).
 *
 * @example
 * ```ts
 * checkZip(bytes, 'USDZ'); // throws MeshmarkError('PARSE', ...) for a zip bomb
 * ```
 */
export function checkZip(bytes: Uint8Array, format: string): ZipEntry[] {
  const v = view(bytes);
  const n = bytes.length;
  if (n < 22 || v.getUint32(0, true) !== 0x04034b50) {
    throw fail(format, 'it is not a ZIP archive (the first bytes are not "PK\\x03\\x04")');
  }
  let eocd = -1;
  for (let at = n - 22; at >= Math.max(0, n - 22 - 0xffff); at--) {
    if (v.getUint32(at, true) === 0x06054b50 && at + 22 + v.getUint16(at + 20, true) === n) {
      eocd = at;
      break;
    }
  }
  if (eocd < 0) throw fail(format, 'the ZIP archive has no end record (truncated?)');
  const count = v.getUint16(eocd + 10, true);
  const cdSize = v.getUint32(eocd + 12, true);
  const cdStart = v.getUint32(eocd + 16, true);
  if (count === 0xffff || cdSize === 0xffffffff || cdStart === 0xffffffff) {
    throw fail(format, 'ZIP64 archives are not read here');
  }
  if (cdStart + cdSize > eocd) throw fail(format, 'the ZIP directory lies past its end record');
  if (count > cdSize / 46) {
    throw fail(format, `the ZIP end record declares ${count} entries its directory cannot hold`);
  }
  const spans: [number, number, string][] = [];
  const entries: ZipEntry[] = [];
  let total = 0;
  const budget = expansionBudget(n);
  let at = cdStart;
  for (let i = 0; i < count; i++) {
    if (at + 46 > cdStart + cdSize || v.getUint32(at, true) !== 0x02014b50) {
      throw fail(format, 'a ZIP directory record is corrupt');
    }
    const method = v.getUint16(at + 10, true);
    const csize = v.getUint32(at + 20, true);
    const size = v.getUint32(at + 24, true);
    const nameLen = v.getUint16(at + 28, true);
    const next = at + 46 + nameLen + v.getUint16(at + 30, true) + v.getUint16(at + 32, true);
    const local = v.getUint32(at + 42, true);
    const name = new TextDecoder().decode(bytes.subarray(at + 46, at + 46 + nameLen));
    if (next > cdStart + cdSize)
      throw fail(format, 'a ZIP directory record runs past the directory');
    if (local + 30 > cdStart || v.getUint32(local, true) !== 0x04034b50) {
      throw fail(format, `the ZIP entry "${name}" has no local header where the directory says`);
    }
    const data = local + 30 + v.getUint16(local + 26, true) + v.getUint16(local + 28, true);
    if (data + csize > cdStart) {
      throw fail(format, `the ZIP entry "${name}" claims more bytes than the archive holds`);
    }
    if (method !== 0 && method !== 8) {
      throw fail(format, `the ZIP entry "${name}" uses compression method ${method}`);
    }
    if ((method === 0 && size !== csize) || (method === 8 && size > csize * DEFLATE_RATIO + 1024)) {
      throw fail(
        format,
        `the ZIP entry "${name}" declares ${size} bytes from ${csize} (a zip bomb?)`,
      );
    }
    total += size;
    if (total > budget) {
      throw fail(format, `the ZIP entries expand to more than ${budget >> 20} MiB; refused`);
    }
    spans.push([local, data + csize, name]);
    entries.push({ name, method, data: bytes.subarray(data, data + csize), size });
    at = next;
  }
  spans.sort((a, b) => a[0] - b[0]);
  for (let i = 1; i < spans.length; i++) {
    const [prev, cur] = [spans[i - 1], spans[i]];
    if (prev !== undefined && cur !== undefined && cur[0] < prev[1]) {
      throw fail(format, `ZIP entries "${prev[2]}" and "${cur[2]}" overlap (a zip bomb's trick)`);
    }
  }
  return entries;
}

/** One member of a checked ZIP archive. */
export interface ZipEntry {
  name: string;
  /** 0 stored, 8 deflated. */
  method: number;
  /** The stored (compressed) bytes. */
  data: Uint8Array;
  /** The declared uncompressed size. */
  size: number;
}

/**
 * Inflates each deflated entry in a stream, stopping the moment one produces more than its
 * declared size (an unzipper that trusts the size would keep going), or expands more than
 * `maxRatio` times (mesh text compresses about 5:1; 64 MiB of one repeated byte 1000:1).
 *
 * @example
 * ```ts
 * await checkInflation(checkZip(bytes, 'AMF'), 'AMF', 200);
 * ```
 */
export async function checkInflation(
  entries: readonly ZipEntry[],
  format: string,
  maxRatio = DEFLATE_RATIO,
): Promise<void> {
  const { Inflate } = await import('three/examples/jsm/libs/fflate.module.js');
  for (const e of entries) {
    if (e.method !== 8) continue;
    if (e.size > e.data.length * maxRatio + 4096) {
      throw fail(
        format,
        `the ZIP entry "${e.name}" expands ${Math.round(e.size / Math.max(1, e.data.length))}:1, more than a mesh file does (a zip bomb?)`,
      );
    }
    let produced = 0;
    const inflate = new Inflate((chunk: Uint8Array) => {
      produced += chunk.length;
      if (produced > e.size) {
        throw fail(
          format,
          `the ZIP entry "${e.name}" inflates to more than the ${e.size} bytes it declares`,
        );
      }
    });
    // Small input pieces: a piece of a bomb expands to at most about a megabyte before the
    // count above sees it.
    for (let at = 0; at < e.data.length; at += 1024) {
      inflate.push(e.data.subarray(at, at + 1024), at + 1024 >= e.data.length);
    }
  }
}

/**
 * Refuses arrays whose declared count is not what they hold: COLLADA's `<float_array count>`
 * and `<accessor count>` and ASCII FBX's `*N { a: ... }`. The loaders size buffers from them.
 *
 * @example
 * ```ts
 * checkDeclaredCounts(text, 'COLLADA');
 * ```
 */
export function checkDeclaredCounts(text: string, format: string): void {
  const tokens = (s: string, sep: RegExp): number =>
    s.split(sep).filter((t) => t.length > 0).length;
  const arrays =
    /<(float_array|int_array|Name_array|IDREF_array|bool_array)\b[^>]*?\bcount="(\d+)"[^>]*>([^<]*)</g;
  for (let m = arrays.exec(text); m !== null; m = arrays.exec(text)) {
    const declared = Number(m[2]);
    const held = tokens(m[3] ?? '', /\s+/);
    if (declared !== held) {
      throw fail(format, `a <${m[1] ?? ''}> declares ${declared} values and holds ${held}`);
    }
  }
  const fbx = /\*(\d+)\s*\{\s*a:([^}]*)\}/g;
  for (let m = fbx.exec(text); m !== null; m = fbx.exec(text)) {
    const declared = Number(m[1]);
    const held = tokens(m[2] ?? '', /[\s,]+/);
    if (declared !== held) {
      throw fail(format, `an array declares *${declared} values and holds ${held}`);
    }
  }
}

/**
 * The text of an XML file once checked: no DTD (so no entity can expand or read another file),
 * tags nested at most {@link MAX_XML_DEPTH} deep, closing tags balanced enough to count.
 *
 * @example
 * ```ts
 * const text = checkXml(bytes, 'COLLADA');
 * ```
 */
export function checkXml(bytes: Uint8Array, format: string): string {
  const text = new TextDecoder().decode(bytes);
  if (/<!DOCTYPE|<!ENTITY/i.test(text)) {
    throw fail(
      format,
      'it declares a DTD or entities (<!DOCTYPE>); refused (entities can expand without bound or read other files)',
    );
  }
  let depth = 0;
  let roots = 0;
  const tag =
    /<(\/?)([^\s/>!?]+)[^>]*?(\/?)>|<!--[\s\S]*?-->|<!\[CDATA\[[\s\S]*?\]\]>|<\?[\s\S]*?\?>/g;
  for (let m = tag.exec(text); m !== null; m = tag.exec(text)) {
    if (m[2] === undefined) continue;
    if (m[1] === '/') depth--;
    else if (m[3] !== '/') {
      if (depth === 0) roots++;
      depth++;
      if (depth > MAX_XML_DEPTH) {
        throw fail(format, `elements nest more than ${MAX_XML_DEPTH} deep; refused`);
      }
    }
    if (depth < 0) throw fail(format, 'a closing tag has no opening tag');
  }
  if (roots === 0) throw fail(format, 'it holds no XML element');
  if (depth !== 0) throw fail(format, 'the XML ends inside an element (truncated?)');
  return text;
}

const FBX_MAGIC = 'Kaydara FBX Binary  \0';

/** True for a binary FBX file (its magic), as opposed to ASCII FBX. */
export function isBinaryFbx(bytes: Uint8Array): boolean {
  return new TextDecoder('latin1').decode(bytes.subarray(0, 21)) === FBX_MAGIC;
}

/**
 * Walks a binary FBX file's node records before the loader does: each record's end inside its
 * parent, property lists inside the record, every array's length matching its stored bytes (or,
 * deflated, within deflate's ratio), all arrays together within the budget, nesting bounded.
 *
 * @example
 * ```ts
 * if (isBinaryFbx(bytes)) checkFbxBinary(bytes);
 * ```
 */
export function checkFbxBinary(bytes: Uint8Array): void {
  const F = 'FBX';
  const v = view(bytes);
  const n = bytes.length;
  if (n < 27) throw fail(F, `truncated: ${n} bytes, less than the 27-byte header`);
  const version = v.getUint32(23, true);
  if (version < 6000 || version > 10000) throw fail(F, `unknown FBX version ${version}`);
  const wide = version >= 7500;
  const head = wide ? 25 : 13;
  const word = (at: number): number =>
    wide ? Number(v.getBigUint64(at, true)) : v.getUint32(at, true);
  const budget = expansionBudget(n);
  let expanded = 0;
  // (offset of the next record, end of the enclosing record)
  const stack: [number, number][] = [[27, n]];
  let topLevel = 0;
  while (stack.length > 0) {
    const top = stack[stack.length - 1];
    if (top === undefined) break;
    const [at, parentEnd] = top;
    const isTop = stack.length === 1;
    // The top level ends at a null record or where only the footer is left.
    if (isTop && at + head + 160 > n) break;
    if (at + head > parentEnd) throw fail(F, `truncated node record at byte ${at}`);
    const end = word(at);
    const numProps = word(at + (wide ? 8 : 4));
    const propLen = word(at + (wide ? 16 : 8));
    const nameLen = v.getUint8(at + head - 1);
    if (end === 0) {
      if (isTop) break;
      stack.pop(); // null record: the parent's children end here
      continue;
    }
    if (end <= at || end > parentEnd) {
      throw fail(
        F,
        `the node record at byte ${at} ends at ${end}, outside its parent (…${parentEnd})`,
      );
    }
    let p = at + head + nameLen;
    const propsEnd = p + propLen;
    if (propsEnd > end) throw fail(F, `the properties of the node at byte ${at} run past its end`);
    if (numProps > propLen)
      throw fail(F, `the node at byte ${at} declares ${numProps} properties in ${propLen} bytes`);
    for (let k = 0; k < numProps; k++) {
      if (p >= propsEnd)
        throw fail(F, `the node at byte ${at} has fewer properties than it declares`);
      const type = String.fromCharCode(v.getUint8(p));
      p += 1;
      const scalar: Record<string, number> = { Y: 2, C: 1, I: 4, F: 4, D: 8, L: 8 };
      const element: Record<string, number> = { f: 4, d: 8, l: 8, i: 4, b: 1, c: 1 };
      const fixed = scalar[type];
      const elem = element[type];
      if (fixed !== undefined) p += fixed;
      else if (type === 'S' || type === 'R') {
        if (p + 4 > propsEnd) throw fail(F, `truncated property at byte ${p}`);
        p += 4 + v.getUint32(p, true);
      } else if (elem !== undefined) {
        if (p + 12 > propsEnd) throw fail(F, `truncated array property at byte ${p}`);
        const length = v.getUint32(p, true);
        const encoding = v.getUint32(p + 4, true);
        const stored = v.getUint32(p + 8, true);
        const size = length * elem;
        if (encoding === 0 && stored !== size) {
          throw fail(
            F,
            `an array at byte ${p} declares ${length} values but stores ${stored} bytes`,
          );
        }
        if (encoding === 1 && size > stored * DEFLATE_RATIO + 1024) {
          throw fail(
            F,
            `an array at byte ${p} claims ${length} values from ${stored} deflated bytes (a bomb?)`,
          );
        }
        if (encoding > 1) throw fail(F, `an array at byte ${p} has unknown encoding ${encoding}`);
        expanded += size;
        if (expanded > budget) {
          throw fail(F, `its arrays expand to more than ${budget >> 20} MiB; refused`);
        }
        p += 12 + stored;
      } else {
        throw fail(F, `unknown property type '${type}' at byte ${p - 1}`);
      }
      if (p > propsEnd) throw fail(F, `a property of the node at byte ${at} runs past its list`);
    }
    top[0] = end;
    if (isTop) topLevel++;
    if (propsEnd < end) {
      if (stack.length >= MAX_RECORD_DEPTH)
        throw fail(F, `nodes nest more than ${MAX_RECORD_DEPTH} deep`);
      stack.push([propsEnd, end]);
    }
    // Children end at `end`: once the walk reaches it the child level is popped.
    for (;;) {
      const t = stack[stack.length - 1];
      if (t === undefined || stack.length === 1 || t[0] < t[1]) break;
      stack.pop();
    }
  }
  if (topLevel === 0) throw fail(F, 'it holds no node records (header only?)');
}

/** 3DS chunks that hold other chunks after `skip` bytes of their own data. */
const TDS_CONTAINERS = new Map<number, number | 'name'>([
  [0x4d4d, 0], // main
  [0x3d3d, 0], // editor
  [0x4000, 'name'], // named object
  [0x4100, 0], // triangle mesh
  [0xafff, 0], // material
  [0xb000, 0], // keyframer
]);

/**
 * Walks a 3DS file's chunk tree: the main chunk first, every chunk at least 6 bytes and inside
 * its parent, vertex and face counts inside their chunk, nesting bounded.
 *
 * @example
 * ```ts
 * check3ds(bytes); // throws for a chunk that claims more bytes than the file has
 * ```
 */
export function check3ds(bytes: Uint8Array): void {
  const F = '3DS';
  const v = view(bytes);
  const n = bytes.length;
  if (n < 6 || v.getUint16(0, true) !== 0x4d4d) {
    throw fail(F, 'wrong magic: a 3DS file starts with the main chunk 0x4D4D');
  }
  const walk = (start: number, end: number, depth: number): void => {
    if (depth > MAX_RECORD_DEPTH) throw fail(F, 'chunks nest too deep');
    let at = start;
    while (at + 6 <= end) {
      const id = v.getUint16(at, true);
      const len = v.getUint32(at + 2, true);
      if (len < 6 || at + len > end) {
        throw fail(
          F,
          `chunk 0x${id.toString(16)} at byte ${at} claims ${len} bytes, outside its parent`,
        );
      }
      const body = at + 6;
      const count = len >= 8 ? v.getUint16(body, true) : 0;
      const per = id === 0x4110 ? 12 : id === 0x4120 ? 8 : id === 0x4140 ? 8 : 0;
      if (per > 0 && (len < 8 || 8 + count * per > len)) {
        throw fail(
          F,
          `chunk 0x${id.toString(16)} at byte ${at} declares ${count} records it cannot hold`,
        );
      }
      const skip = TDS_CONTAINERS.get(id);
      if (skip === 'name') {
        let z = body;
        while (z < at + len && v.getUint8(z) !== 0) z++;
        walk(z + 1, at + len, depth + 1);
      } else if (skip !== undefined) {
        walk(body + skip, at + len, depth + 1);
      }
      at += len;
    }
  };
  const mainLen = v.getUint32(2, true);
  if (mainLen > n)
    throw fail(F, `the main chunk claims ${mainLen} bytes, the file has ${n} (truncated?)`);
  walk(0, Math.min(n, mainLen), 0);
}

// How big a dropped mesh is before the core sees it: a vertex estimate from the file's header (or
// a byte scan of OBJ and ASCII STL), and what the page says about it: refused past the core's
// WebAssembly limit, a notice past the proxy threshold, nothing below.

import { extensionOf } from './files.js';

/**
 * Raw vertices (as the file stores them) past which the core refuses a mesh in WebAssembly, with
 * `TOO_LARGE`, but only once it has parsed the whole file. Mirrors `WASM_RAW_VERTEX_LIMIT` in
 * crate/src/pipeline/admit.rs: change both together.
 */
export const WASM_RAW_VERTEX_LIMIT = 15_000_000;

/**
 * Welded vertices past which the core marks a proxy and reads the mark back against the original
 * only. Mirrors `REDUCE_ABOVE` in crate/src/mesh/proxy.rs.
 */
export const REDUCE_ABOVE = 1_500_000;

/** Vertices of the proxy the core marks instead (`PROXY_VERTICES` in crate/src/mesh/proxy.rs). */
const PROXY_VERTICES = 500_000;

/** How much of a file's start holds its header: PLY comments can run long, OFF's cannot. */
const HEAD_BYTES = 1 << 20;

/**
 * A .gltf is read whole to count its accessors; past this its text (buffers as data: URIs) is
 * near the longest string JavaScript holds, so the core is left to judge it.
 */
const GLTF_TEXT_MAX = 256 << 20;

/** A mesh's size as guessed before parsing it. */
export interface VertexEstimate {
  /** Vertices as the file stores them: what the core's {@link WASM_RAW_VERTEX_LIMIT} counts. */
  raw: number;
  /** Vertices once coincident positions are joined: what {@link REDUCE_ABOVE} counts. */
  welded: number;
}

/** Counts lines that start (after blanks) with a keyword followed by a blank, across chunks. */
class LineCounter {
  count = 0;
  /** Keyword bytes matched on this line so far; -1 once the line is decided. */
  private matched = 0;
  private readonly keyword: Uint8Array;

  constructor(keyword: string) {
    this.keyword = new TextEncoder().encode(keyword);
  }

  feed(chunk: Uint8Array): void {
    const key = this.keyword;
    let i = 0;
    while (i < chunk.length) {
      if (this.matched < 0) {
        // indexOf runs natively, so a scan costs about a memory pass, not a JS loop per byte.
        const newline = chunk.indexOf(10, i);
        if (newline < 0) return;
        this.matched = 0;
        i = newline + 1;
        continue;
      }
      const c = chunk[i]!;
      if (c === 10) this.matched = 0;
      else if (this.matched === key.length) {
        if (c === 32 || c === 9) this.count++;
        this.matched = -1;
        continue;
      } else if (this.matched > 0 || !(c === 32 || c === 9 || c === 13)) {
        // `| 0x20` folds ASCII case: an ASCII STL may shout VERTEX.
        this.matched = (c | 0x20) === key[this.matched] ? this.matched + 1 : -1;
      }
      i++;
    }
  }
}

const latin1 = (bytes: Uint8Array): string => new TextDecoder('latin1').decode(bytes);

function plyVertices(head: Uint8Array): number | undefined {
  const text = latin1(head.subarray(0, HEAD_BYTES));
  if (!text.startsWith('ply')) return undefined;
  const end = text.indexOf('end_header');
  const header = end < 0 ? text : text.slice(0, end);
  const count = /^[ \t]*element[ \t]+vertex[ \t]+(\d+)/m.exec(header)?.[1];
  return count === undefined ? undefined : Number(count);
}

function offVertices(head: Uint8Array): number | undefined {
  const text = latin1(head.subarray(0, 64 << 10)).replace(/^\u00ef\u00bb\u00bf/, '');
  const tokens = text
    .replace(/#[^\n]*/g, ' ')
    .trim()
    .split(/\s+/, 3);
  const first = tokens[0] ?? '';
  // The keyword ([ST][C][N]OFF) may stand alone or carry the counts on its own line.
  const count = first.toUpperCase().endsWith('OFF') ? tokens[1] : first;
  return count !== undefined && /^\d+$/.test(count) ? Number(count) : undefined;
}

/** A binary STL's facet count, when the file's size matches it (as the core decides binary). */
function binaryStlFacets(head: Uint8Array, size: number): number | undefined {
  if (head.length < 84) return undefined;
  const facets = new DataView(head.buffer, head.byteOffset, 84).getUint32(80, true);
  return 84 + 50 * facets === size ? facets : undefined;
}

function looksAsciiStl(head: Uint8Array): boolean {
  return /^\s*solid/i.test(latin1(head.subarray(0, 512)).replace(/^\u00ef\u00bb\u00bf/, ''));
}

/**
 * From a triangle soup's corners (three per facet) to its welded vertices: a closed triangle mesh
 * has about two facets per vertex, so about one vertex per six corners.
 */
const soupEstimate = (corners: number): VertexEstimate => ({
  raw: corners,
  welded: Math.round(corners / 6),
});

const same = (vertices: number): VertexEstimate => ({ raw: vertices, welded: vertices });

/**
 * The core counts each POSITION accessor once however many nodes show its mesh, and reads only
 * triangle primitives (modes 4 to 6, 4 when unset); counted over every mesh, shown or not.
 */
function gltfVertices(json: unknown): number | undefined {
  if (typeof json !== 'object' || json === null) return undefined;
  const root = json as {
    meshes?: { primitives?: { attributes?: { POSITION?: unknown }; mode?: unknown }[] }[];
    accessors?: { count?: unknown }[];
  };
  const seen = new Set<number>();
  let total = 0;
  for (const mesh of root.meshes ?? []) {
    for (const primitive of mesh.primitives ?? []) {
      const mode = typeof primitive.mode === 'number' ? primitive.mode : 4;
      const position = primitive.attributes?.POSITION;
      if (mode < 4 || typeof position !== 'number' || seen.has(position)) continue;
      seen.add(position);
      const count = root.accessors?.[position]?.count;
      if (typeof count !== 'number') return undefined;
      total += count;
    }
  }
  return total;
}

/** Where a GLB's JSON chunk ends (it starts at byte 20), or undefined when `head` is no GLB. */
function glbJsonEnd(head: Uint8Array): number | undefined {
  if (head.length < 20 || latin1(head.subarray(0, 4)) !== 'glTF') return undefined;
  const view = new DataView(head.buffer, head.byteOffset, 20);
  if (view.getUint32(16, true) !== 0x4e4f534a) return undefined; // "JSON"
  return 20 + view.getUint32(12, true);
}

/** The JSON chunk of a GLB, or undefined when `head` does not hold all of it. */
function glbJson(head: Uint8Array): Uint8Array | undefined {
  const end = glbJsonEnd(head);
  return end !== undefined && head.length >= end ? head.subarray(20, end) : undefined;
}

function jsonVertices(text: Uint8Array): number | undefined {
  try {
    return gltfVertices(JSON.parse(new TextDecoder().decode(text)));
  } catch {
    return undefined;
  }
}

/**
 * Estimates the vertices of the mesh file `name` (format by extension) from `bytes`, its start or
 * all of it, without parsing the mesh; `size` is the whole file's length. PLY and OFF headers and
 * a binary STL's facet count are read from the start (an STL's raw vertices are three per facet,
 * welded about half its facets); a GLB's JSON chunk and a whole .gltf have their POSITION accessor
 * counts summed; OBJ `v` lines and ASCII STL `vertex` lines are counted, which needs every byte.
 * Undefined when it cannot tell: 3MF (a zip), the formats the library converts, a partial OBJ,
 * a malformed header (the core then says what is wrong).
 *
 * @example
 * ```ts
 * const header = new TextEncoder().encode('ply\nformat binary_little_endian 1.0\nelement vertex 20000000\n');
 * estimateVertices('scan.ply', header, 300e6); // { raw: 20000000, welded: 20000000 }
 * ```
 */
export function estimateVertices(
  name: string,
  bytes: Uint8Array,
  size = bytes.length,
): VertexEstimate | undefined {
  const whole = bytes.length >= size;
  const counted = (keyword: string): number | undefined => {
    if (!whole) return undefined;
    const counter = new LineCounter(keyword);
    counter.feed(bytes);
    return counter.count;
  };
  switch (extensionOf(name)) {
    case 'ply':
      return maybe(plausible(plyVertices(bytes), size), same);
    case 'off':
      return maybe(plausible(offVertices(bytes), size), same);
    case 'obj':
      return maybe(counted('v'), same);
    case 'stl': {
      const facets = binaryStlFacets(bytes, size);
      if (facets !== undefined) return soupEstimate(3 * facets);
      return looksAsciiStl(bytes) ? maybe(counted('vertex'), soupEstimate) : undefined;
    }
    case 'glb': {
      const json = glbJson(bytes);
      return json === undefined ? undefined : maybe(jsonVertices(json), same);
    }
    case 'gltf':
      return whole ? maybe(jsonVertices(bytes), same) : undefined;
    default:
      return undefined;
  }
}

/**
 * A declared count the file has room for: every vertex takes at least three bytes (three one-byte
 * binary coordinates; a text line takes more). A header that declares more is broken, which the
 * core says in its own words before reading any vertex.
 */
function plausible(declared: number | undefined, size: number): number | undefined {
  return declared !== undefined && declared * 3 <= size ? declared : undefined;
}

function maybe(
  count: number | undefined,
  make: (count: number) => VertexEstimate,
): VertexEstimate | undefined {
  return count === undefined || !Number.isSafeInteger(count) ? undefined : make(count);
}

async function slice(file: Blob, start: number, end: number): Promise<Uint8Array> {
  return new Uint8Array(await file.slice(start, end).arrayBuffer());
}

/** Streams `file` through a {@link LineCounter}: the page never holds more than a chunk of it. */
async function countLines(file: Blob, keyword: string): Promise<number> {
  const counter = new LineCounter(keyword);
  const reader = file.stream().getReader();
  for (;;) {
    const { done, value } = await reader.read();
    if (done) return counter.count;
    counter.feed(value);
  }
}

/**
 * {@link estimateVertices} for a picked or dropped file, reading only what it needs: the header
 * (1 MiB), a GLB's JSON chunk, a whole .gltf up to 256 MiB, or a stream through an OBJ or ASCII
 * STL (linear, a chunk at a time, so the page stays responsive). Never rejects: a file that
 * cannot be read resolves to undefined, and the core reports the problem as it would have.
 *
 * @example
 * ```ts
 * const estimate = await estimateFile(file); // { raw: 35947, welded: 35947 } for the bunny
 * ```
 */
export async function estimateFile(file: File): Promise<VertexEstimate | undefined> {
  try {
    const ext = extensionOf(file.name);
    if (ext === 'gltf') {
      if (file.size > GLTF_TEXT_MAX) return undefined;
      return estimateVertices(file.name, await slice(file, 0, file.size), file.size);
    }
    const head = await slice(file, 0, HEAD_BYTES);
    if (ext === 'obj') return same(await countLines(file, 'v'));
    if (ext === 'stl' && binaryStlFacets(head, file.size) === undefined && looksAsciiStl(head)) {
      return soupEstimate(await countLines(file, 'vertex'));
    }
    const jsonEnd = ext === 'glb' ? glbJsonEnd(head) : undefined;
    if (jsonEnd !== undefined && jsonEnd > head.length && jsonEnd <= GLTF_TEXT_MAX) {
      return estimateVertices(file.name, await slice(file, 0, jsonEnd), file.size);
    }
    return estimateVertices(file.name, head, file.size);
  } catch {
    return undefined;
  }
}

/** What the page does with a file of this size. */
export type SizeVerdict =
  | { kind: 'fine' }
  /** Past {@link WASM_RAW_VERTEX_LIMIT}: the operation must not start; `message` says why. */
  | { kind: 'refuse'; message: string }
  /** Past {@link REDUCE_ABOVE}: the operation runs through a proxy; `message` is a notice. */
  | { kind: 'proxy'; message: string };

/**
 * What the file is used for: marked, checked alongside the other of a suspect/original pair, or
 * checked as a suspect without its original (where a proxy's mark cannot be read back).
 */
export type SizeUse = 'mark' | 'check' | 'blind';

/** A count as people read an estimate: three significant digits, "35,900", "20,000,000". */
export function roughCount(n: number): string {
  const unit = n < 1000 ? 1 : 10 ** (Math.floor(Math.log10(n)) - 2);
  return (Math.round(n / unit) * unit).toLocaleString('en');
}

/**
 * Decides whether file `name` of `estimate` vertices may go to the core for `use`, and in what
 * words: refused past {@link WASM_RAW_VERTEX_LIMIT} raw vertices (the core would spend minutes
 * parsing it and then refuse it, or run out of memory first), a notice past
 * {@link REDUCE_ABOVE} welded ones, fine otherwise and when the size is unknown.
 *
 * @example
 * ```ts
 * sizeVerdict('scan.ply', { raw: 20e6, welded: 20e6 }, 'mark').kind; // 'refuse'
 * sizeVerdict('scan.ply', { raw: 2e6, welded: 2e6 }, 'mark').kind; // 'proxy'
 * ```
 */
export function sizeVerdict(
  name: string,
  estimate: VertexEstimate | undefined,
  use: SizeUse,
): SizeVerdict {
  if (estimate === undefined) return { kind: 'fine' };
  const limit = WASM_RAW_VERTEX_LIMIT.toLocaleString('en');
  if (estimate.raw > WASM_RAW_VERTEX_LIMIT) {
    return {
      kind: 'refuse',
      message:
        `${name} has about ${roughCount(estimate.raw)} vertices; this page can mark or check ` +
        `meshes up to ${limit} vertices (WebAssembly's 4 GB memory). Simplify it first, e.g. ` +
        `with MeshLab's Quadric Edge Collapse Decimation or Blender's Decimate modifier, to ` +
        `under ${limit} vertices.`,
    };
  }
  if (estimate.welded <= REDUCE_ABOVE) return { kind: 'fine' };
  const size =
    `${name} has about ${roughCount(estimate.welded)} vertices, more than ` +
    `${REDUCE_ABOVE.toLocaleString('en')}`;
  const words: Record<SizeUse, string> = {
    mark:
      `${size}: it will be marked through a proxy of about ` +
      `${PROXY_VERTICES.toLocaleString('en')} vertices, which takes longer, and its mark reads ` +
      `back against the original only (keep the unmarked file to verify copies).`,
    check: `${size}: it is read through a proxy, which takes longer.`,
    blind:
      `${size}: a mark on a mesh this size reads back against the original only. Drop the ` +
      `unmarked original too.`,
  };
  return { kind: 'proxy', message: words[use] };
}

const estimates = new WeakMap<File, Promise<VertexEstimate | undefined>>();

/**
 * {@link estimateFile}, once per file: a file is estimated when it is chosen and the estimate
 * awaited again when the operation starts.
 *
 * @example
 * ```ts
 * const verdict = sizeVerdict(file.name, await estimateOnce(file), 'mark');
 * ```
 */
export function estimateOnce(file: File): Promise<VertexEstimate | undefined> {
  let estimate = estimates.get(file);
  if (estimate === undefined) {
    estimate = estimateFile(file);
    estimates.set(file, estimate);
  }
  return estimate;
}

// Files in formats the core does not parse (FBX, USD, COLLADA, 3DS, AMF): told apart by name
// and content, checked by ./guards.ts, loaded with three.js's example loaders (no DOM, textures
// skipped), every mesh placed in world space, and handed to the core as a binary PLY.

import { MeshmarkError } from '../errors.js';
import type { MeshFile } from '../mesh-file.js';
import type { ExtractReport } from '../reports.js';
import { readScene, type ScenePart } from '../three-scene.js';
import {
  check3ds,
  checkDeclaredCounts,
  checkFbxBinary,
  checkInflation,
  checkXml,
  checkZip,
  isBinaryFbx,
} from './guards.js';

/** The formats read through three.js loaders, by the name the reports use. */
export type ForeignFormat = 'FBX' | 'USDZ' | 'USDA' | 'USDC' | 'COLLADA' | '3DS' | 'AMF';

/** Extensions (lowercase, no dot) of the formats read through three.js loaders. */
export const FOREIGN_EXTENSIONS = ['fbx', 'usdz', 'usda', 'usdc', 'usd', 'dae', '3ds', 'amf'];

/** Every extension the fronts accept, core formats and these together. */
export const ALL_EXTENSIONS = [
  'obj',
  'ply',
  'off',
  'stl',
  'glb',
  'gltf',
  '3mf',
  ...FOREIGN_EXTENSIONS,
];

const latin1 = (bytes: Uint8Array, n: number): string =>
  new TextDecoder('latin1').decode(bytes.subarray(0, n));

/**
 * The format of a file the core does not read itself, from its extension, else from its first
 * bytes; null for anything else (the core's own formats, or unknown files the core refuses).
 *
 * @example
 * ```ts
 * foreignFormat('chair.fbx', bytes); // 'FBX'
 * foreignFormat('chair.obj', bytes); // null
 * ```
 */
export function foreignFormat(name: string, bytes: Uint8Array): ForeignFormat | null {
  const ext = name.toLowerCase().split('.').pop() ?? '';
  const head = latin1(bytes, 512);
  const usd = (): ForeignFormat =>
    head.startsWith('PK') ? 'USDZ' : head.startsWith('PXR-USDC') ? 'USDC' : 'USDA';
  switch (ext) {
    case 'fbx':
      return 'FBX';
    case 'usdz':
      return 'USDZ';
    case 'usdc':
      return 'USDC';
    case 'usda':
      return 'USDA';
    case 'usd':
      return usd();
    case 'dae':
      return 'COLLADA';
    case '3ds':
      return '3DS';
    case 'amf':
      return 'AMF';
    default:
      break;
  }
  if (head.startsWith('Kaydara FBX Binary') || /^\s*; FBX \d/.test(head)) return 'FBX';
  if (head.startsWith('PXR-USDC')) return 'USDC';
  if (head.startsWith('#usda')) return 'USDA';
  if (/<COLLADA[\s>]/.test(head)) return 'COLLADA';
  if (/^(\uFEFF)?(<\?xml[^>]*>\s*)?<amf[\s>]/.test(head)) return 'AMF';
  return null;
}

/** A foreign file read: the mesh as a file the core reads, and what was left out. */
export interface ForeignMesh {
  /**
   * Every mesh of the file in world space (a geometry several meshes show, once per mesh up to
   * four times): `<name>.ply` (binary, doubles) for one mesh, `<name>.obj` with an object per
   * mesh for several, so the core reads each on its own as well (a model found among others)
   * and tells which copy of an instanced geometry the mark was made on.
   */
  file: MeshFile;
  /** The format the file came in. */
  format: ForeignFormat;
  /** Meshes read (a shared geometry once per mesh, up to four times). */
  meshes: number;
  /** What the loader dropped or warned about (textures, unsupported features), deduplicated. */
  notes: string[];
}

type Loaded = { traverse(f: (o: unknown) => void): void };

/** Loaders and three's ImageLoader, imported on first use so core-only callers never load three. */
async function three(): Promise<typeof import('three')> {
  return import('three');
}

/**
 * A DOMParser for the XML loaders: the browser's, or in Node @xmldom/xmldom's (set on
 * globalThis with `Node`, which three's COLLADA parser reads, only where they are missing).
 */
async function ensureDom(): Promise<void> {
  const g = globalThis as { DOMParser?: unknown; Node?: unknown };
  if (g.DOMParser !== undefined && g.Node !== undefined) return;
  const xmldom = await import('@xmldom/xmldom');
  class QuietParser extends xmldom.DOMParser {
    constructor() {
      // Any error stops the parse (a malformed file is refused, not half read).
      super({ onError: xmldom.onErrorStopParsing });
    }
  }
  // Element navigation three's AMF loader uses and xmldom lacks.
  type Nav = { nextSibling: Nav | null; firstChild: Nav | null; nodeType: number };
  const element = (n: Nav | null, next: (x: Nav) => Nav | null): Nav | null => {
    while (n !== null && n.nodeType !== 1) n = next(n);
    return n;
  };
  const proto = xmldom.Node.prototype as object;
  if (!('nextElementSibling' in proto)) {
    Object.defineProperty(proto, 'nextElementSibling', {
      get(this: Nav) {
        return element(this.nextSibling, (x) => x.nextSibling);
      },
    });
    Object.defineProperty(proto, 'firstElementChild', {
      get(this: Nav) {
        return element(this.firstChild, (x) => x.nextSibling);
      },
    });
  }
  g.DOMParser ??= NamedAttributesParser(QuietParser);
  g.Node ??= xmldom.Node;
}

/**
 * A DOMParser whose elements' `attributes` can also be read by name (`attributes.unit`), as in
 * browsers: three's AMF loader reads them that way, xmldom only indexes them.
 */
function NamedAttributesParser(Base: new () => { parseFromString(t: string, m: string): unknown }) {
  return class extends Base {
    override parseFromString(text: string, mime: string): unknown {
      const doc = super.parseFromString(text, mime) as { documentElement?: unknown } | undefined;
      interface Attribute {
        name: string;
      }
      interface El {
        attributes?: { length: number; [k: number]: Attribute | undefined; [k: string]: unknown };
        childNodes?: ArrayLike<El | undefined>;
      }
      const todo: El[] = doc?.documentElement === undefined ? [] : [doc.documentElement as El];
      for (let el = todo.pop(); el !== undefined; el = todo.pop()) {
        const attrs = el.attributes;
        if (attrs !== undefined) {
          for (let i = 0; i < attrs.length; i++) {
            const a: Attribute | undefined = attrs[i];
            if (a !== undefined && !(a.name in attrs)) attrs[a.name] = a;
          }
        }
        const kids = el.childNodes;
        for (let i = 0; i < (kids?.length ?? 0); i++) {
          const kid = kids?.[i];
          if (kid !== undefined) todo.push(kid);
        }
      }
      return doc;
    }
  };
}

/**
 * Runs a synchronous loader parse with texture loading switched off (three's ImageLoader needs a
 * DOM; the geometry does not need images) and the loaders' console warnings collected as notes.
 */
async function quietly<T>(parse: () => T, notes: Set<string>): Promise<T> {
  const { ImageLoader } = await three();
  const proto = ImageLoader.prototype as unknown as { load: (...a: unknown[]) => unknown };
  const load = proto.load;
  const { warn, log, error, info, debug } = console;
  const note = (...a: unknown[]): void => {
    notes.add(a.map((x) => (x instanceof Error ? x.message : String(x))).join(' '));
  };
  proto.load = () => undefined;
  // FBX cameras read the window's size; a worker or Node has no window.
  const g = globalThis as { window?: unknown };
  const noWindow = g.window === undefined;
  if (noWindow) g.window = { innerWidth: 1, innerHeight: 1 };
  console.warn = note;
  console.log = note;
  console.error = note;
  console.info = note;
  console.debug = note;
  try {
    return parse();
  } finally {
    proto.load = load;
    if (noWindow) delete g.window;
    Object.assign(console, { warn, log, error, info, debug });
  }
}

function arrayBuffer(bytes: Uint8Array): ArrayBuffer {
  return bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
}

async function load(format: ForeignFormat, bytes: Uint8Array, notes: Set<string>): Promise<Loaded> {
  switch (format) {
    case 'FBX': {
      if (isBinaryFbx(bytes)) checkFbxBinary(bytes);
      else checkDeclaredCounts(checkAsciiFbx(bytes), format);
      const { FBXLoader } = await import('three/examples/jsm/loaders/FBXLoader.js');
      return quietly(() => new FBXLoader().parse(arrayBuffer(bytes), ''), notes);
    }
    case 'USDZ':
    case 'USDA':
    case 'USDC': {
      if (format === 'USDZ') await checkInflation(checkZip(bytes, format), format, 200);
      if (format === 'USDA') checkUsda(bytes);
      const { USDLoader } = await import('three/examples/jsm/loaders/USDLoader.js');
      return quietly(() => new USDLoader().parse(arrayBuffer(bytes), ''), notes);
    }
    case 'COLLADA': {
      const text = checkXml(bytes, format);
      checkDeclaredCounts(text, format);
      await ensureDom();
      const { ColladaLoader } = await import('three/examples/jsm/loaders/ColladaLoader.js');
      const out = await quietly(() => new ColladaLoader().parse(text, ''), notes);
      if (out === null) throw new MeshmarkError('PARSE', 'not a valid COLLADA file');
      return out.scene;
    }
    case '3DS': {
      check3ds(bytes);
      const { TDSLoader } = await import('three/examples/jsm/loaders/TDSLoader.js');
      return quietly(() => new TDSLoader().parse(arrayBuffer(bytes), ''), notes);
    }
    case 'AMF': {
      if (latin1(bytes, 2) === 'PK') await checkInflation(checkZip(bytes, format), format, 200);
      else checkXml(bytes, format);
      await ensureDom();
      const { AMFLoader } = await import('three/examples/jsm/loaders/AMFLoader.js');
      return quietly(() => new AMFLoader().parse(arrayBuffer(bytes)), notes);
    }
  }
}

/** ASCII FBX: text, nesting bounded (the loader's parser keeps one frame per open brace). */
function checkAsciiFbx(bytes: Uint8Array): string {
  const head = latin1(bytes, 4096);
  if (!/^\s*;/.test(head) && !/FBXHeaderExtension/.test(head)) {
    throw new MeshmarkError('PARSE', 'not a valid FBX file: neither binary FBX nor ASCII FBX');
  }
  checkBraces(bytes, 'FBX', 0x7b, 0x7d);
  return new TextDecoder().decode(bytes);
}

/** USDA: nesting bounded, and no composition arcs (references, payloads, sublayers) to follow. */
function checkUsda(bytes: Uint8Array): void {
  if (!latin1(bytes, 5).startsWith('#usda')) {
    throw new MeshmarkError('PARSE', 'not a valid USDA file: it does not start with "#usda"');
  }
  checkBraces(bytes, 'USDA', 0x7b, 0x7d);
  checkBraces(bytes, 'USDA', 0x28, 0x29);
}

function checkBraces(bytes: Uint8Array, format: string, open: number, close: number): void {
  let depth = 0;
  let quoted = false;
  for (const c of bytes) {
    if (c === 0x22) quoted = !quoted;
    if (quoted) continue;
    if (c === open && ++depth > 256) {
      throw new MeshmarkError(
        'PARSE',
        `not a valid ${format} file: blocks nest more than 256 deep`,
      );
    }
    if (c === close) depth--;
  }
  if (depth !== 0) {
    throw new MeshmarkError('PARSE', `not a valid ${format} file: unbalanced blocks (truncated?)`);
  }
}

/** Binary little-endian PLY: double x, y, z per vertex, uint32 triangles. */
function toPly(positions: Float64Array, indices: Uint32Array): Uint8Array {
  const vertices = positions.length / 3;
  const faces = indices.length / 3;
  const header = new TextEncoder().encode(
    'ply\nformat binary_little_endian 1.0\ncomment written by meshmark from a foreign format\n' +
      `element vertex ${vertices}\nproperty double x\nproperty double y\nproperty double z\n` +
      `element face ${faces}\nproperty list uchar uint vertex_indices\nend_header\n`,
  );
  const out = new Uint8Array(header.length + vertices * 24 + faces * 13);
  out.set(header);
  const v = new DataView(out.buffer);
  let at = header.length;
  for (const x of positions) {
    v.setFloat64(at, x, true);
    at += 8;
  }
  for (let f = 0; f < faces; f++) {
    v.setUint8(at, 3);
    for (let k = 0; k < 3; k++) v.setUint32(at + 1 + 4 * k, indices[3 * f + k] ?? 0, true);
    at += 13;
  }
  return out;
}

/**
 * OBJ text with one object per part (`o` and the part's name, made unique, so no two parts join),
 * coordinates written as the shortest decimal that reads back as the same double: exact, like
 * the PLY, and with the parts the core reads on its own.
 */
function toObj(positions: Float64Array, indices: Uint32Array, parts: ScenePart[]): Uint8Array {
  const lines: string[] = ['# written by meshmark from a foreign format'];
  for (let i = 0; i < positions.length; i += 3) {
    lines.push(`v ${positions[i]} ${positions[i + 1]} ${positions[i + 2]}`);
  }
  const taken = new Set<string>();
  let face = 0;
  parts.forEach((part, k) => {
    const base = part.name.replace(/\s+/g, ' ').trim() || `mesh ${k}`;
    let name = base;
    for (let n = 2; taken.has(name); n++) name = `${base} (${n})`;
    taken.add(name);
    lines.push(`o ${name}`);
    // Faces come part after part, each using only its part's vertices.
    const next = parts[k + 1]?.first ?? Infinity;
    for (; face < indices.length && indices[face]! < next; face += 3) {
      lines.push(`f ${indices[face]! + 1} ${indices[face + 1]! + 1} ${indices[face + 2]! + 1}`);
    }
  });
  lines.push('');
  return new TextEncoder().encode(lines.join('\n'));
}

/**
 * Reads a file in one of the {@link ForeignFormat}s with three.js's loader for it, every mesh in
 * world space (a geometry several meshes share once per mesh, up to four times: the file is
 * only read, so every copy can be its own object), into a file the core reads: a binary PLY, or
 * an OBJ with an object per mesh when there are several. Throws a `PARSE` (or `NO_FACES`)
 * {@link MeshmarkError} for a broken or hostile file; the message does not name the file.
 *
 * @example
 * ```ts
 * const { file, format } = await readForeign({ bytes, name: 'chair.fbx' });
 * const report = await extractFile(file.bytes, file.name, { key });
 * ```
 */
export async function readForeign(input: MeshFile): Promise<ForeignMesh> {
  const format = foreignFormat(input.name, input.bytes);
  if (format === null) {
    throw new MeshmarkError(
      'UNKNOWN_FORMAT',
      `${input.name} is not in a format read through three.js`,
    );
  }
  if (input.bytes.length === 0) {
    throw new MeshmarkError('PARSE', `not a valid ${format} file: the file is empty (0 bytes)`);
  }
  const notes = new Set<string>();
  let root: Loaded;
  try {
    root = await load(format, input.bytes, notes);
  } catch (e) {
    if (e instanceof MeshmarkError) throw e;
    const why =
      e instanceof RangeError && /call stack/i.test(e.message)
        ? 'its nodes nest too deep or refer to each other in a cycle'
        : e instanceof Error
          ? e.message
          : String(e);
    throw new MeshmarkError('PARSE', `not a valid ${format} file: ${why.slice(0, 300)}`);
  }
  const { positions, indices, parts } = readScene(format, root, true);
  for (let i = 0; i < positions.length; i++) {
    if (!Number.isFinite(positions[i])) {
      throw new MeshmarkError(
        'NON_FINITE',
        `vertex ${Math.floor(i / 3)} has a coordinate that is not a finite number`,
      );
    }
  }
  const vertices = positions.length / 3;
  const bad = indices.findIndex((i) => i >= vertices);
  if (bad >= 0) {
    throw new MeshmarkError(
      'INDEX_OUT_OF_RANGE',
      `face ${Math.floor(bad / 3)} refers to vertex ${indices[bad]}, but there are only ${vertices} vertices`,
    );
  }
  const stem = input.name.replace(/\.[^./\\]*$/, '');
  return {
    file:
      parts.length < 2
        ? { name: `${stem}.ply`, bytes: toPly(positions, indices) }
        : { name: `${stem}.obj`, bytes: toObj(positions, indices, parts) },
    format,
    meshes: parts.length,
    notes: [...notes],
  };
}

const CORE_FORMATS: Record<string, string> = {
  obj: 'OBJ',
  ply: 'PLY',
  off: 'OFF',
  stl: 'STL',
  glb: 'GLB',
  gltf: 'glTF',
  '3mf': '3MF',
};

/**
 * The name of the format a file came in, for reports: a {@link ForeignFormat}, else the core
 * format its extension names (`OBJ`, `GLB`, `3MF`, ...); undefined when neither says.
 *
 * @example
 * ```ts
 * formatName('found.usdz', bytes); // 'USDZ'
 * formatName('found.obj', bytes); // 'OBJ'
 * ```
 */
export function formatName(name: string, bytes: Uint8Array): string | undefined {
  return foreignFormat(name, bytes) ?? CORE_FORMATS[name.toLowerCase().split('.').pop() ?? ''];
}

/**
 * The error for marking a file that is read but not written: it names the formats to mark
 * instead.
 *
 * @example
 * ```ts
 * throw notMarkable('FBX');
 * ```
 */
export function notMarkable(format: ForeignFormat): MeshmarkError {
  return new MeshmarkError(
    'READ_ONLY_FORMAT',
    `${format} files are read (as a suspect or an original) but not marked: meshmark writes ` +
      `only the formats it can change in place (glTF/GLB, OBJ, PLY, OFF, STL, 3MF). Mark the ` +
      `model in one of those, then export it to ${format}`,
  );
}

/**
 * `report` with the suspect's format named (see {@link formatName}), for every front's reports.
 *
 * @example
 * ```ts
 * return withFormat(report, bytes, 'found.fbx'); // report.format === 'FBX'
 * ```
 */
export function withFormat(report: ExtractReport, bytes: Uint8Array, name: string): ExtractReport {
  const format = formatName(name, bytes);
  return format === undefined ? report : { ...report, format };
}

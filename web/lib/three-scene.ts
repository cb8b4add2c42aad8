// three.js geometry as the core sees it: every Mesh of an Object3D (or one BufferGeometry) read
// into one world-space position and index array, and marked positions written back into cloned
// geometries in each mesh's local space, in the attribute's own storage type.

import type {
  BufferAttribute,
  BufferGeometry,
  InterleavedBufferAttribute,
  Mesh,
  Object3D,
} from 'three';
import { MeshmarkError } from './errors.js';

/** A BufferGeometry or an Object3D whose Mesh descendants (and itself) are read. */
export type GeometrySource = BufferGeometry | Object3D;

type PositionAttribute = BufferAttribute | InterleavedBufferAttribute;

/** One geometry in the combined mesh: where its vertices start, and how it is placed. */
export interface ScenePart {
  geometry: BufferGeometry;
  /** First vertex of this geometry in the combined arrays. */
  first: number;
  /** World matrix (column-major, as three stores it), or null for a bare geometry. */
  world: readonly number[] | null;
  /** The name of the mesh that placed it (empty when it has none or is a bare geometry). */
  name: string;
}

/** A source read as one world-space mesh. */
export interface SceneMesh {
  positions: Float64Array;
  indices: Uint32Array;
  parts: ScenePart[];
}

function isGeometry(value: unknown): value is BufferGeometry {
  return (value as { isBufferGeometry?: unknown } | null)?.isBufferGeometry === true;
}

function isObject3D(value: unknown): value is Object3D {
  return (value as { isObject3D?: unknown } | null)?.isObject3D === true;
}

function isMesh(value: Object3D): value is Mesh {
  return (value as { isMesh?: unknown }).isMesh === true && isGeometry((value as Mesh).geometry);
}

/**
 * The 3×3 inverse of a column-major 4×4 matrix's linear part (row-major result), or null.
 *
 * @example
 * ```ts
 * inverseLinear(mesh.matrixWorld.elements); // null for a zero-scale mesh
 * ```
 */
export function inverseLinear(m: readonly number[]): number[][] | null {
  const a = (r: number, c: number): number => m[c * 4 + r] ?? 0;
  const cof = (r: number, c: number): number => {
    const rows = [0, 1, 2].filter((i) => i !== r);
    const cols = [0, 1, 2].filter((i) => i !== c);
    const [r0 = 0, r1 = 0] = rows;
    const [c0 = 0, c1 = 0] = cols;
    const minor = a(r0, c0) * a(r1, c1) - a(r0, c1) * a(r1, c0);
    return (r + c) % 2 === 0 ? minor : -minor;
  };
  const det = a(0, 0) * cof(0, 0) + a(0, 1) * cof(0, 1) + a(0, 2) * cof(0, 2);
  if (!Number.isFinite(det) || det === 0) return null;
  // inverse = adjugate / det, the adjugate being the transposed cofactor matrix.
  return [0, 1, 2].map((r) => [0, 1, 2].map((c) => cof(c, r) / det));
}

function positionOf(geometry: BufferGeometry): PositionAttribute | undefined {
  const position = geometry.getAttribute('position') as PositionAttribute | undefined;
  if (position === undefined) return undefined;
  if (position.itemSize !== 3) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `a position attribute has ${position.itemSize} components per vertex, not 3`,
    );
  }
  return position;
}

/** Most copies {@link readScene} writes of a geometry several meshes show, with `instances`. */
const MOST_INSTANCES = 4;

/**
 * The geometries a source shows, each once: a BufferGeometry as it is; for an Object3D every
 * Mesh in it, depth first, placed by its world matrix. A geometry shared by several meshes has
 * one set of vertices, so (like the glTF reader) it joins once, where its first mesh puts it;
 * a mesh whose matrix has zero scale shows nothing and leaves the geometry to a later one.
 * With `instances` (a file only read, never written back), a shared geometry joins once per
 * mesh, up to {@link MOST_INSTANCES} times.
 */
function partsOf(what: string, source: unknown, instances: boolean): Omit<ScenePart, 'first'>[] {
  if (isGeometry(source))
    return positionOf(source) === undefined ? [] : [{ geometry: source, world: null, name: '' }];
  if (!isObject3D(source)) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `${what} must be a three.js BufferGeometry or Object3D`,
    );
  }
  source.updateWorldMatrix(true, true);
  const parts: Omit<ScenePart, 'first'>[] = [];
  const seen = new Map<BufferGeometry, number>();
  source.traverse((o) => {
    if (!isMesh(o) || positionOf(o.geometry) === undefined) return;
    const shown = seen.get(o.geometry) ?? 0;
    if (shown >= (instances ? MOST_INSTANCES : 1)) return;
    const world = o.matrixWorld.elements;
    if (inverseLinear(world) === null) return;
    seen.set(o.geometry, shown + 1);
    parts.push({ geometry: o.geometry, world: [...world], name: o.name });
  });
  return parts;
}

/**
 * Reads a BufferGeometry or Object3D into one world-space mesh: positions as doubles (x, y, z
 * per vertex, geometry after geometry) and three indices per triangle (a non-indexed geometry's
 * vertices taken three at a time). Groups and draw ranges are ignored: every triangle counts.
 * A geometry several meshes show joins once, where its first mesh puts it; with `instances`
 * (for a file that is only read: a foreign format) once per mesh, up to four times, so the core
 * can tell which copy carries the mark when an exporter listed the instances in another order.
 *
 * @example
 * ```ts
 * const { positions, indices, parts } = readScene('suspect', gltf.scene);
 * ```
 */
export function readScene(what: string, source: unknown, instances = false): SceneMesh {
  const found = partsOf(what, source, instances);
  if (found.length === 0) {
    throw new MeshmarkError('NO_FACES', `${what} holds no mesh with a position attribute`);
  }
  const parts: ScenePart[] = [];
  let vertices = 0;
  let corners = 0;
  for (const p of found) {
    const count = positionOf(p.geometry)?.count ?? 0;
    parts.push({ ...p, first: vertices });
    vertices += count;
    corners += p.geometry.index?.count ?? count - (count % 3);
  }
  const positions = new Float64Array(vertices * 3);
  const indices = new Uint32Array(corners);
  let at = 0;
  for (const { geometry, first, world: m } of parts) {
    const position = positionOf(geometry);
    if (position === undefined) continue;
    for (let i = 0; i < position.count; i++) {
      const x = position.getX(i);
      const y = position.getY(i);
      const z = position.getZ(i);
      const o = (first + i) * 3;
      if (m === null) {
        positions[o] = x;
        positions[o + 1] = y;
        positions[o + 2] = z;
      } else {
        for (let r = 0; r < 3; r++) {
          positions[o + r] =
            (m[r] ?? 0) * x + (m[4 + r] ?? 0) * y + (m[8 + r] ?? 0) * z + (m[12 + r] ?? 0);
        }
      }
    }
    const index = geometry.index;
    if (index !== null) {
      for (let j = 0; j < index.count; j++) indices[at++] = index.getX(j) + first;
    } else {
      for (let j = 0; j < position.count - (position.count % 3); j++) indices[at++] = j + first;
    }
  }
  return { positions, indices, parts };
}

const INTEGER_RANGE = new Map<unknown, [number, number]>([
  [Int8Array, [-128, 127]],
  [Uint8Array, [0, 255]],
  [Uint8ClampedArray, [0, 255]],
  [Int16Array, [-32768, 32767]],
  [Uint16Array, [0, 65535]],
  [Int32Array, [-2147483648, 2147483647]],
  [Uint32Array, [0, 4294967295]],
]);

/**
 * Bits per stored coordinate when positions are stored as integers, else null.
 *
 * @example
 * ```ts
 * integerBits(quantizedGeometry); // 16 for Int16 positions
 * ```
 */
export function integerBits(geometry: BufferGeometry): number | null {
  const position = positionOf(geometry);
  if (
    position === undefined ||
    (position as { isFloat16BufferAttribute?: boolean }).isFloat16BufferAttribute
  )
    return null;
  const array = 'isInterleavedBufferAttribute' in position ? position.data.array : position.array;
  const range = INTEGER_RANGE.get(array.constructor);
  return range === undefined ? null : Math.round(Math.log2(range[1] - range[0] + 1));
}

/**
 * Sets coordinate `c` of vertex `i` as the attribute stores it: floats as they are, integers
 * rounded to the nearest step (normalized ones scaled as three.js and glTF do) and clamped, where
 * a plain typed-array store would truncate.
 */
function writeCoordinate(attr: PositionAttribute, i: number, c: number, value: number): void {
  if ((attr as { isFloat16BufferAttribute?: boolean }).isFloat16BufferAttribute) {
    attr.setComponent(i, c, value);
    return;
  }
  const interleaved = 'isInterleavedBufferAttribute' in attr;
  const array = interleaved ? attr.data.array : attr.array;
  const at = interleaved ? i * attr.data.stride + attr.offset + c : i * attr.itemSize + c;
  const range = INTEGER_RANGE.get(array.constructor);
  if (range === undefined) {
    array[at] = value;
    return;
  }
  const [lo, hi] = range;
  const scaled = attr.normalized ? value * hi : value;
  array[at] = Math.min(hi, Math.max(lo, Math.round(scaled)));
}

/** How written geometries treat their normals. */
export type NormalsMode = 'keep' | 'recompute';

/**
 * Clones each part's geometry with the marked world positions written back in its local space
 * (the world displacement taken through the inverse of the mesh's linear part, as the glTF
 * writer does); every other attribute, the index, groups and morph attributes are the clone's
 * copies of the input's. Bounding volumes the input had are recomputed.
 *
 * @example
 * ```ts
 * const marked = writeScene(read, markedPositions, 'keep'); // Map: input → marked geometry
 * ```
 */
export function writeScene(
  read: SceneMesh,
  marked: Float64Array,
  normals: NormalsMode,
): Map<BufferGeometry, BufferGeometry> {
  const out = new Map<BufferGeometry, BufferGeometry>();
  for (const { geometry, first, world } of read.parts) {
    const clone = geometry.clone();
    const position = positionOf(clone);
    if (position === undefined) continue;
    const inverse = world === null ? null : inverseLinear(world);
    for (let i = 0; i < position.count; i++) {
      const o = (first + i) * 3;
      const d = [0, 1, 2].map((k) => (marked[o + k] ?? 0) - (read.positions[o + k] ?? 0));
      // An unmoved vertex keeps its stored bits (no round trip through the matrix).
      if (d[0] === 0 && d[1] === 0 && d[2] === 0) continue;
      const local = [position.getX(i), position.getY(i), position.getZ(i)];
      for (let c = 0; c < 3; c++) {
        const value =
          inverse === null
            ? (marked[o + c] ?? 0)
            : (local[c] ?? 0) + (inverse[c] ?? []).reduce((s, v, k) => s + v * (d[k] ?? 0), 0);
        writeCoordinate(position, i, c, value);
      }
    }
    if ('isInterleavedBufferAttribute' in position) position.data.needsUpdate = true;
    else position.needsUpdate = true;
    if (normals === 'recompute' && clone.getAttribute('normal') !== undefined) {
      clone.computeVertexNormals();
    }
    if (geometry.boundingBox !== null) clone.computeBoundingBox();
    if (geometry.boundingSphere !== null) clone.computeBoundingSphere();
    out.set(geometry, clone);
  }
  return out;
}

/**
 * A clone of `root` (Object3D.clone: materials shared, hierarchy copied) whose meshes show the
 * marked geometries.
 *
 * @example
 * ```ts
 * scene.add(cloneWith(gltf.scene, writeScene(read, marked, 'keep')));
 * ```
 */
export function cloneWith(root: Object3D, marked: Map<BufferGeometry, BufferGeometry>): Object3D {
  const clone = root.clone(true);
  const originals: Object3D[] = [];
  root.traverse((o) => originals.push(o));
  let k = 0;
  clone.traverse((o) => {
    const from = originals[k++];
    if (from !== undefined && isMesh(from) && isMesh(o)) {
      o.geometry = marked.get(from.geometry) ?? o.geometry;
    }
  });
  return clone;
}

export { isGeometry, isObject3D };

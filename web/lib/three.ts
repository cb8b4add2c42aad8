// The three.js level: mark a loaded BufferGeometry or a whole Object3D (every Mesh, in world
// space, as one mark) and get new geometries back; read a mark from a loaded suspect scene.
// Only types come from 'three' (objects are told by their isMesh/isBufferGeometry flags), so
// any copy of three.js works and importing meshmark never loads it.

import type { BufferGeometry, Object3D } from 'three';
import { embedPositions, extractPositions } from './arrays.js';
import { MeshmarkError } from './errors.js';
import type { OnProgress } from './progress.js';
import { readBack } from './readback.js';
import type { EmbedReport, ExtractReport } from './reports.js';
import {
  cloneWith,
  integerBits,
  isGeometry,
  readScene,
  writeScene,
  type GeometrySource,
  type NormalsMode,
} from './three-scene.js';

export type { GeometrySource, NormalsMode } from './three-scene.js';

/** What to embed in a three.js geometry or scene, and how. */
export interface EmbedGeometryOptions {
  /** Secret passphrase; the same one is needed to find the mark again. */
  key: string;
  /** `hex:` followed by 16 hex digits, or up to 8 bytes of UTF-8 text. */
  message: string;
  /** Scheme strength; omitted, the scheme picks its default. */
  strength?: number;
  /** Scheme name; omitted, the default scheme. */
  scheme?: string;
  /**
   * `'keep'` (default): normals stay as they were, like the file level, which changes positions
   * only (the mark moves vertices by about 0.01 % of the model's size, so authored normals and
   * their hard edges stay right). `'recompute'`: `computeVertexNormals()` on every marked
   * geometry that had normals.
   */
  normals?: NormalsMode;
  onProgress?: OnProgress;
}

/** A marked BufferGeometry. */
export interface EmbedGeometryResult {
  /** A clone of the input with new positions; every other attribute, groups, morphs as they were. */
  geometry: BufferGeometry;
  /** As embedFile's; `format` is empty. */
  report: EmbedReport;
}

/** A marked Object3D. */
export interface EmbedSceneResult {
  /**
   * A clone of the input (`Object3D.clone()`: hierarchy copied, materials shared) whose meshes
   * show the marked geometries, ready to add to a scene or hand to an exporter. A skinned
   * mesh's clone still refers to the input's bones (as with any `clone()`): for skinned models
   * swap `geometries` into the loaded scene, or clone with three's SkeletonUtils first.
   */
  object: Object3D;
  /** Each input geometry (a shared one once) → its marked clone, to swap into a scene in place. */
  geometries: Map<BufferGeometry, BufferGeometry>;
  /** One report for the whole object: the mark spans all its meshes. */
  report: EmbedReport;
}

/** How to look for a mark in a three.js geometry or scene. */
export interface ExtractGeometryOptions {
  /** The passphrase the mark was made with. */
  key: string;
  /** The unmarked original (geometry or scene), for informed extraction. */
  original?: GeometrySource;
  /** The message expected; the report then counts `bitErrors`. */
  message?: string;
  /** Scheme name; omitted, the default scheme. */
  scheme?: string;
  onProgress?: OnProgress;
}

/**
 * Embeds a mark in a three.js BufferGeometry, or in every Mesh of an Object3D (a loaded glTF
 * scene, say) taken together in world space, so one mark spans the object the way the file
 * level marks a glTF asset as a whole. Returns new geometries with only `position` changed,
 * written back in each mesh's local space and in the attribute's own storage (interleaved,
 * Float32, normalized integers: rounded, with the read-back in `report.quantization`); the
 * input is not modified. A geometry shared by several meshes is marked once, where its first
 * mesh (depth first) places it.
 *
 * @example
 * ```ts
 * import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
 * import { embedGeometry } from 'meshmark';
 *
 * const gltf = await new GLTFLoader().loadAsync('duck.glb');
 * const { object, report } = await embedGeometry(gltf.scene, { key: 'secret', message: 'buyer42' });
 * scene.add(object);
 * console.log(report.payload, report.mrmsPercent);
 * ```
 */
export async function embedGeometry(
  geometry: BufferGeometry,
  options: EmbedGeometryOptions,
): Promise<EmbedGeometryResult>;
export async function embedGeometry(
  object: Object3D,
  options: EmbedGeometryOptions,
): Promise<EmbedSceneResult>;
export async function embedGeometry(
  source: GeometrySource,
  options: EmbedGeometryOptions,
): Promise<EmbedGeometryResult | EmbedSceneResult> {
  const normals = options.normals ?? 'keep';
  if (normals !== 'keep' && normals !== 'recompute') {
    throw new MeshmarkError('INVALID_ARGUMENT', "normals must be 'keep' or 'recompute'");
  }
  const read = readScene('the geometry', source);
  const { positions, report } = await embedPositions(read.positions, read.indices, options);
  const geometries = writeScene(read, positions, normals);
  const bits = read.parts.map((p) => integerBits(p.geometry)).filter((b) => b !== null);
  if (bits.length > 0) {
    // Integer storage rounds the marked positions: read the mark back from what was written,
    // as embedFile does for quantized glTF, so the caller knows whether it survived.
    const written = readScene('the marked geometry', writtenSource(source, geometries));
    const mark = { key: options.key, message: options.message, scheme: options.scheme };
    const original = { positions: read.positions, indices: read.indices };
    const back = await readBack((informed) =>
      extractPositions(written.positions, written.indices, informed ? { ...mark, original } : mark),
    );
    report.quantization = { bits: Math.min(...bits), ...back };
    if (report.quantization.informedBitErrors > 0 || report.quantization.blindBitErrors > 0) {
      report.warnings.push(
        `positions are stored as ${report.quantization.bits}-bit integers and rounding weakened the mark ` +
          `(${report.quantization.blindBitErrors} bit errors read alone, ${report.quantization.informedBitErrors} against the original); ` +
          'raise the strength or store float positions',
      );
    }
  }
  if (isGeometry(source)) {
    const geometry = geometries.get(source);
    if (geometry === undefined)
      throw new MeshmarkError('INTERNAL', 'the marked geometry is missing');
    return { geometry, report };
  }
  return { object: cloneWith(source, geometries), geometries, report };
}

/** The marked counterpart of `source`, for reading back what was written. */
function writtenSource(
  source: GeometrySource,
  geometries: Map<BufferGeometry, BufferGeometry>,
): GeometrySource {
  return isGeometry(source) ? (geometries.get(source) ?? source) : cloneWith(source, geometries);
}

/**
 * Looks for a mark in a three.js BufferGeometry or Object3D (every Mesh in world space, as
 * {@link embedGeometry} reads it): blind, or informed against `options.original`, which
 * survives re-posing, remeshing and cropping. A scene loaded from any file the marked model was
 * exported to reads back like the file itself.
 *
 * @example
 * ```ts
 * const suspect = await new GLTFLoader().loadAsync('found-online.glb');
 * const original = await new GLTFLoader().loadAsync('duck.glb');
 * const report = await extractGeometry(suspect.scene, { key: 'secret', original: original.scene });
 * if (report.detected) console.log(report.message ?? report.payload, report.pValue);
 * ```
 */
export async function extractGeometry(
  suspect: GeometrySource,
  options: ExtractGeometryOptions,
): Promise<ExtractReport> {
  const read = readScene('the suspect', suspect);
  const original =
    options.original === undefined ? undefined : readScene('the original', options.original);
  return extractPositions(read.positions, read.indices, {
    key: options.key,
    message: options.message,
    scheme: options.scheme,
    onProgress: options.onProgress,
    original:
      original === undefined
        ? undefined
        : { positions: original.positions, indices: original.indices },
  });
}

/**
 * {@link extractGeometry} under the name a viewer reaches for: verify a loaded scene, against
 * the original when it is given.
 *
 * @example
 * ```ts
 * const report = await verifyScene(loaded.scene, { key: 'secret', original: shipped.scene });
 * ```
 */
export const verifyScene = extractGeometry;

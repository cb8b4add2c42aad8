// Marking and reading a mesh given as typed arrays (positions x, y, z per vertex; indices three
// per triangle, or none for a triangle soup): the wrappers over the core's embedMesh/extractMesh.

import { markOptions, optionalString, readOptions } from './check.js';
import { guard, MeshmarkError } from './errors.js';
import { loadCore } from './loader.js';
import { coreProgress, type OnProgress } from './progress.js';
import type { EmbedReport, ExtractReport } from './reports.js';
import { coreReport, takePositions } from './results.js';

/** Vertex positions, x, y, z per vertex. */
export type PositionArray = Float32Array | Float64Array;

/** Triangle corners, three vertex indices per triangle; `null`: vertices 0,1,2 / 3,4,5 / ... */
export type IndexArray = Uint32Array | Uint16Array | null;

/** What to embed in a mesh given as arrays, and how (names as {@link EmbedOptions}). */
export interface EmbedPositionsOptions {
  key: string;
  message: string;
  strength?: number;
  scheme?: string;
  onProgress?: OnProgress;
}

/** A marked copy of the positions and what marking did. */
export interface EmbedPositionsResult<P extends PositionArray> {
  /** The marked positions: same vertices, same order, same array type as the input. */
  positions: P;
  /** As {@link EmbedResult}'s report; `format` is empty. */
  report: EmbedReport;
}

/** How to look for a mark in a mesh given as arrays (names as {@link ExtractOptions}). */
export interface ExtractPositionsOptions {
  key: string;
  /** The unmarked original, for informed extraction. */
  original?: { positions: PositionArray; indices: IndexArray };
  message?: string;
  scheme?: string;
  onProgress?: OnProgress;
}

/** The two arrays as the core takes them, checked: Float64Array positions, Uint32Array indices. */
export interface CoreMesh {
  positions: Float64Array;
  indices: Uint32Array;
}

/**
 * Checks a mesh given as arrays and converts it for the core. Finite coordinates and indices in
 * range are checked by the core (codes `NON_FINITE`, `INDEX_OUT_OF_RANGE`), as for files.
 *
 * @example
 * ```ts
 * const { positions, indices } = coreMesh('positions', geometryPositions, null);
 * ```
 */
export function coreMesh(what: string, positions: unknown, indices: unknown): CoreMesh {
  if (!(positions instanceof Float32Array || positions instanceof Float64Array)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be a Float32Array or Float64Array`);
  }
  if (positions.length % 3 !== 0) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `${what} holds ${positions.length} numbers, not a multiple of 3 (x, y, z per vertex)`,
    );
  }
  const vertices = positions.length / 3;
  const f64 = positions instanceof Float64Array ? positions : Float64Array.from(positions);
  if (indices === null || indices === undefined) {
    if (vertices % 3 !== 0) {
      throw new MeshmarkError(
        'INVALID_ARGUMENT',
        `without indices every 3 vertices make a triangle, but there are ${vertices} vertices`,
      );
    }
    const soup = new Uint32Array(vertices);
    for (let i = 0; i < vertices; i++) soup[i] = i;
    return { positions: f64, indices: soup };
  }
  if (!(indices instanceof Uint32Array || indices instanceof Uint16Array)) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `the indices of ${what} must be a Uint32Array, a Uint16Array or null`,
    );
  }
  if (indices.length % 3 !== 0) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `the indices of ${what} hold ${indices.length} numbers, not a multiple of 3 (one triangle is 3)`,
    );
  }
  return {
    positions: f64,
    indices: indices instanceof Uint32Array ? indices : Uint32Array.from(indices),
  };
}

/**
 * Embeds a mark in a mesh given as typed arrays and returns the marked positions: the same
 * vertices in the same order, in the input's array type (a Float32Array stays one, rounded from
 * the core's doubles), so they drop into a vertex buffer as they are. Vertices that share a
 * position are welded first, so a non-indexed mesh (`indices` null) is marked as the surface it
 * shows. The input arrays are not changed.
 *
 * @example
 * ```ts
 * import { embedPositions } from 'meshmark';
 *
 * const { positions, report } = await embedPositions(mesh.positions, mesh.indices, {
 *   key: 'correct horse battery staple',
 *   message: 'buyer42',
 * });
 * console.log(report.payload, report.mrmsPercent);
 * ```
 */
export async function embedPositions<P extends PositionArray>(
  positions: P,
  indices: IndexArray,
  options: EmbedPositionsOptions,
): Promise<EmbedPositionsResult<P>> {
  const mesh = coreMesh('positions', positions, indices);
  const { key, message, strength } = markOptions(options);
  const scheme = optionalString('scheme', options.scheme);
  const progress = coreProgress(options.onProgress);
  const core = await loadCore();
  const { positions: marked, report } = takePositions(
    guard(() =>
      core.embedMesh(mesh.positions, mesh.indices, key, message, strength, scheme, progress),
    ),
  );
  const result = (positions instanceof Float32Array ? Float32Array.from(marked) : marked) as P;
  return { positions: result, report };
}

/**
 * Looks for a mark in a mesh given as typed arrays: blind, or informed with `options.original`
 * (the unmarked arrays; survives remeshing, cropping and re-posing). A clean mesh is not an
 * error: its report says `detected: false`.
 *
 * @example
 * ```ts
 * import { extractPositions } from 'meshmark';
 *
 * const report = await extractPositions(suspect.positions, suspect.indices, {
 *   key: 'correct horse battery staple',
 *   original: { positions: mesh.positions, indices: mesh.indices },
 * });
 * if (report.detected) console.log(report.message ?? report.payload);
 * ```
 */
export async function extractPositions(
  positions: PositionArray,
  indices: IndexArray,
  options: ExtractPositionsOptions,
): Promise<ExtractReport> {
  const mesh = coreMesh('positions', positions, indices);
  const original =
    options.original === undefined
      ? undefined
      : coreMesh('original.positions', options.original.positions, options.original.indices);
  const { key, message } = readOptions(options);
  const scheme = optionalString('scheme', options.scheme);
  const progress = coreProgress(options.onProgress);
  const core = await loadCore();
  return coreReport<ExtractReport>(() =>
    core.extractMesh(
      mesh.positions,
      mesh.indices,
      key,
      original?.positions,
      original?.indices,
      message,
      scheme,
      progress,
    ),
  );
}

// Marking a mesh file: the typed wrapper over the core's embedFile, which owns the wasm object's
// free() so callers only ever see plain bytes and a report.

import { guard } from './errors.js';
import {
  parseReport,
  optionalNumber,
  optionalString,
  requireBytes,
  requireString,
} from './check.js';
import { loadCore } from './loader.js';

/** What to embed and how. */
export interface EmbedOptions {
  /** Secret passphrase; the same one is needed to find the mark again. */
  key: string;
  /** `hex:` followed by 16 hex digits (a 64-bit payload), or up to 8 bytes of UTF-8 text. */
  message: string;
  /** Scheme strength; omitted, the scheme picks its default. */
  strength?: number;
  /** Scheme name; omitted, the default scheme. */
  scheme?: string;
}

/** What an embed did (field names as in the CLI's JSON). */
export interface EmbedReport {
  /** Scheme used. */
  scheme: string;
  /** Strength used. */
  strength: number;
  /** Carriers used. */
  capacity: number;
  /** Patches the mesh was split into. */
  patches: number;
  /** Vertices in the file. */
  vertices: number;
  /** Vertices after welding coincident positions: the ones the computation sees. */
  weldedVertices: number;
  /** Triangles after welding. */
  faces: number;
  /** The 64-bit payload embedded, 16 lowercase hex digits. */
  payload: string;
  /** Root mean square vertex displacement, % of the bounding-box diagonal. */
  mrmsPercent: number;
  /** Symmetric Hausdorff distance between input and output, % of the diagonal. */
  hausdorffPercent: number;
  /** Largest vertex displacement, % of the diagonal. */
  maxDisplacementPercent: number;
  /** File format of input and output, e.g. "OBJ". */
  format: string;
}

/** A marked file and what marking it did. */
export interface EmbedResult {
  /** The marked file, in the input's format. */
  bytes: Uint8Array;
  /** Capacity, distortion and the payload written. */
  report: EmbedReport;
}

/**
 * Embeds a mark in a mesh file (OBJ, PLY, OFF or STL, told by `name`'s extension) and returns
 * the marked file in the same format. Throws a {@link MeshmarkError} for a bad file or option.
 *
 * @example
 * ```ts
 * import { readFile, writeFile } from 'node:fs/promises';
 * import { embedFile } from 'meshmark';
 *
 * const { bytes, report } = await embedFile(await readFile('spot.obj'), 'spot.obj', {
 *   key: 'correct horse battery staple',
 *   message: 'buyer42',
 * });
 * await writeFile('spot.marked.obj', bytes);
 * console.log(report.capacity, report.mrmsPercent);
 * ```
 */
export async function embedFile(
  bytes: Uint8Array,
  name: string,
  options: EmbedOptions,
): Promise<EmbedResult> {
  requireBytes('bytes', bytes);
  requireString('name', name);
  const key = requireString('key', options.key);
  const message = requireString('message', options.message);
  const strength = optionalNumber('strength', options.strength);
  const scheme = optionalString('scheme', options.scheme);
  const core = await loadCore();
  const out = guard(() => core.embedFile(bytes, name, key, message, strength, scheme));
  try {
    return {
      bytes: guard(() => out.takeBytes()),
      report: parseReport<EmbedReport>(guard(() => out.report)),
    };
  } finally {
    out.free();
  }
}

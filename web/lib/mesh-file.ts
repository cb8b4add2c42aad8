// A mesh file in memory (bytes, a name whose extension tells the format, the files it refers to)
// and how a list of them crosses the wasm boundary: names as one JSON array, contents
// concatenated, each length, so the core unpacks them in one copy.

import { requireBytes, requireString } from './check.js';
import { MeshmarkError } from './errors.js';

/** A mesh file in memory: its bytes and its name (the extension tells the format). */
export interface MeshFile {
  bytes: Uint8Array;
  name: string;
  /** Files this one refers to (a `.gltf`'s external buffers), for the original in extraction. */
  siblings?: MeshFile[];
}

/** The three flat arguments the core takes for a list of files, or three undefineds for none. */
export type PackedFiles = [string | undefined, Uint8Array | undefined, Uint32Array | undefined];

/**
 * Checks that `files` is an array of `{ bytes, name }` and returns copies of that shape (their
 * own siblings dropped: only a main file has them).
 *
 * @example
 * ```ts
 * const siblings = checkFiles('siblings', options.siblings ?? []);
 * ```
 */
export function checkFiles(what: string, files: readonly MeshFile[]): MeshFile[] {
  if (!Array.isArray(files)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be an array of { bytes, name }`);
  }
  return files.map((f, i) => ({
    bytes: requireBytes(`${what}[${i}].bytes`, f.bytes),
    name: requireString(`${what}[${i}].name`, f.name),
  }));
}

/**
 * Checks and packs `files` for the core (undefined or empty: no files).
 *
 * @example
 * ```ts
 * core.extractFile(bytes, name, key, ...rest, ...packFiles('siblings', options.siblings));
 * ```
 */
export function packFiles(what: string, files: readonly MeshFile[] | undefined): PackedFiles {
  if (files === undefined) return [undefined, undefined, undefined];
  const checked = checkFiles(what, files);
  if (checked.length === 0) return [undefined, undefined, undefined];
  const lengths = new Uint32Array(checked.map((f) => f.bytes.length));
  const bytes = new Uint8Array(lengths.reduce((sum, n) => sum + n, 0));
  let at = 0;
  for (const f of checked) {
    bytes.set(f.bytes, at);
    at += f.bytes.length;
  }
  return [JSON.stringify(checked.map((f) => f.name)), bytes, lengths];
}

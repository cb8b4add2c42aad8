// Sibling files (a .gltf's external buffers) packed for the wasm boundary: names as one JSON
// array, contents concatenated, each length; the core unpacks them in one copy.

import { MeshmarkError } from './errors.js';
import { requireBytes, requireString } from './check.js';
import type { MeshFile } from './extract.js';

/** The three flat arguments the core takes for a list of files, or three undefineds for none. */
export type PackedFiles = [string | undefined, Uint8Array | undefined, Uint32Array | undefined];

/** Checks and packs `files` (undefined or empty: no siblings). */
export function packFiles(what: string, files: readonly MeshFile[] | undefined): PackedFiles {
  if (files === undefined) return [undefined, undefined, undefined];
  if (!Array.isArray(files)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `${what} must be an array of { bytes, name }`);
  }
  if (files.length === 0) return [undefined, undefined, undefined];
  const lengths = new Uint32Array(files.length);
  let total = 0;
  files.forEach((f, i) => {
    requireBytes(`${what}[${i}].bytes`, f.bytes);
    requireString(`${what}[${i}].name`, f.name);
    lengths[i] = f.bytes.length;
    total += f.bytes.length;
  });
  const bytes = new Uint8Array(total);
  let at = 0;
  for (const f of files) {
    bytes.set(f.bytes, at);
    at += f.bytes.length;
  }
  return [JSON.stringify(files.map((f) => f.name)), bytes, lengths];
}

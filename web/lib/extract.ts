// Reading a mark back: the typed wrapper over the core's extractFile, blind (suspect alone) or
// informed (against the original), with the verdict as a typed report.

import { checkFile, optionalString, readOptions } from './check.js';
import { plainInput } from './decompress.js';
import { withFormat } from './formats/index.js';
import { loadCore } from './loader.js';
import { packFiles, type MeshFile } from './mesh-file.js';
import { coreProgress, type OnProgress } from './progress.js';
import type { ExtractReport } from './reports.js';
import { coreReport } from './results.js';

/** How to look for a mark. */
export interface ExtractOptions {
  /** The passphrase the mark was made with. */
  key: string;
  /** The unmarked original, for informed extraction (survives remeshing, cropping, posing). */
  original?: MeshFile;
  /** The message expected; the report then counts `bitErrors`. */
  message?: string;
  /** Scheme name; omitted, the default scheme. */
  scheme?: string;
  /** Files the suspect refers to: a `.gltf`'s external `.bin` buffers. */
  siblings?: MeshFile[];
  /**
   * Called as the core works: `{ phase, done, total }` with phases `"spectra"` (patch bases of
   * the mesh read, most of the time), `"registration"` (informed: aligning the suspect) and
   * `"mark"`.
   */
  onProgress?: OnProgress;
}

/**
 * Looks for a mark made with `options.key` in a suspect mesh file. Throws a
 * {@link MeshmarkError} for a bad file or option; a clean mesh is not an error, its report says
 * `detected: false`.
 *
 * @example
 * ```ts
 * import { readFile } from 'node:fs/promises';
 * import { extractFile } from 'meshmark';
 *
 * const report = await extractFile(await readFile('found-online.obj'), 'found-online.obj', {
 *   key: 'correct horse battery staple',
 *   original: { bytes: await readFile('spot.obj'), name: 'spot.obj' },
 * });
 * if (report.detected) console.log(`marked: ${report.message ?? report.payload} (p = ${report.pValue})`);
 * ```
 */
export async function extractFile(
  bytes: Uint8Array,
  name: string,
  options: ExtractOptions,
): Promise<ExtractReport> {
  checkFile(bytes, name);
  const { key, message } = readOptions(options);
  const scheme = optionalString('scheme', options.scheme);
  const original = options.original;
  const progress = coreProgress(options.onProgress);
  if (original !== undefined) checkFile(original.bytes, original.name, 'original.');
  const core = await loadCore();
  // Compressed glTF is decoded first (the core reads raw accessors only), suspect and
  // original alike, the way embedding decoded it.
  const s = (await plainInput({ bytes, name, siblings: options.siblings })).file;
  const o = original === undefined ? undefined : (await plainInput(original)).file;
  const report = coreReport<ExtractReport>(() =>
    core.extractFile(
      s.bytes,
      s.name,
      key,
      o?.bytes,
      o?.name,
      message,
      scheme,
      ...packFiles('siblings', s.siblings),
      ...packFiles('original.siblings', o?.siblings),
      progress,
    ),
  );
  return withFormat(report, bytes, name);
}

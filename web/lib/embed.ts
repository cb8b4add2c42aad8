// Marking a mesh file: the typed wrapper over the core's embedFile, with a compressed glTF input
// decoded first and the output re-compressed on request; callers see plain bytes and a report.

import { checkFile, markOptions, optionalString } from './check.js';
import { plainInput } from './decompress.js';
import { notMarkable } from './formats/index.js';
import { guard, MeshmarkError } from './errors.js';
import { loadCore } from './loader.js';
import { packFiles, type MeshFile } from './mesh-file.js';
import { coreProgress, type OnProgress } from './progress.js';
import { recompressOutput, type Recompression } from './recompress.js';
import type { EmbedReport } from './reports.js';
import { takeOutputs } from './results.js';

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
  /** Files the input refers to: a `.gltf`'s external `.bin` buffers, named as its URIs say. */
  siblings?: MeshFile[];
  /**
   * Name of the main output file; rewritten external buffers are named after its stem
   * (`<stem>.bin`, or `<stem>_N.bin` for buffer N when several change). Default:
   * `<input stem>.marked.<ext>`.
   */
  outputName?: string;
  /**
   * Re-compress a glTF output (`.glb`, or a `.gltf` with its buffers inside): `'meshopt'`
   * (lossless on positions) or `'draco'` (quantizes positions to 16 bits). The marked file is
   * read back after compression and the report's `warnings` say whether the mark weakened.
   */
  recompress?: Recompression;
  /**
   * Called as the core works: `{ phase, done, total }` with phases `"spectra"` (patch bases,
   * most of the time), `"mark"` and `"write"`.
   */
  onProgress?: OnProgress;
}

/** A marked file and what marking it did. */
export interface EmbedResult {
  /** The marked file, in the input's format. */
  bytes: Uint8Array;
  /**
   * Every output file, the main one (`bytes`, named `outputName`) first, then each rewritten
   * external buffer of a `.gltf`, under the name its URI in the main file now gives.
   */
  files: MeshFile[];
  /** Capacity, distortion and the payload written. */
  report: EmbedReport;
}

/**
 * Embeds a mark in a mesh file (OBJ, PLY, OFF, STL, GLB or glTF, told by `name`'s extension)
 * and returns the marked file in the same format. A `.gltf` with external buffers needs them
 * in `options.siblings`. Draco- or meshopt-compressed glTF is decoded first and written
 * uncompressed (the report's `warnings` say so). Throws a {@link MeshmarkError} for a bad file
 * or option.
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
  checkFile(bytes, name);
  const { key, message, strength } = markOptions(options);
  const scheme = optionalString('scheme', options.scheme);
  const outputName = optionalString('outputName', options.outputName);
  const progress = coreProgress(options.onProgress);
  const plain = await plainInput({ bytes, name, siblings: options.siblings });
  if (plain.foreign !== undefined) throw notMarkable(plain.foreign);
  const packed = packFiles('siblings', plain.file.siblings);
  const core = await loadCore();
  const { files, report } = takeOutputs(
    guard(() =>
      core.embedFile(
        plain.file.bytes,
        name,
        key,
        message,
        strength,
        scheme,
        ...packed,
        outputName,
        progress,
      ),
    ),
    plain.warnings,
  );
  const main = files[0];
  if (main === undefined) throw new MeshmarkError('INTERNAL', 'the core returned no file');
  if (options.recompress !== undefined) {
    await recompressOutput(files, report, options.recompress, {
      key,
      message,
      scheme,
      original: { bytes, name, siblings: options.siblings },
    });
  }
  return { bytes: main.bytes, files, report };
}

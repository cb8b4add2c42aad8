// Reading a mark back: the typed wrapper over the core's extractFile, blind (suspect alone) or
// informed (against the original), with the verdict as a typed report.

import { guard } from './errors.js';
import { plainInput } from './outputs.js';
import { packFiles } from './siblings.js';
import { optionalString, parseReport, requireBytes, requireString } from './check.js';
import { loadCore } from './loader.js';
import { coreProgress, type OnProgress } from './progress.js';

/** A mesh file in memory: its bytes and its name (the extension tells the format). */
export interface MeshFile {
  bytes: Uint8Array;
  name: string;
  /** Files this one refers to (a `.gltf`'s external buffers), for the original in extraction. */
  siblings?: MeshFile[];
}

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

/** What an extraction found (field names as in the CLI's JSON). */
export interface ExtractReport {
  /** The payload read, 16 lowercase hex digits. */
  payload: string;
  /** The payload as text, when it is text. */
  message: string | null;
  /** Whether a mark made with this key is present. */
  detected: boolean;
  /** Chance that an unmarked mesh, or a wrong key, scores at least this high. */
  pValue: number;
  /** Bits that differ from `options.message`, when it was given. */
  bitErrors?: number;
  /** Chance of at least this many matching bits by luck, when a message was given. */
  messagePValue?: number;
  /** "blind" (suspect alone) or "informed" (against the original). */
  evidence: 'blind' | 'informed';
  /** Scheme used. */
  scheme: string;
  /** Carriers that voted. */
  carriers: number;
  /** Bits with no surviving carrier: payload bits (classic, robust blind) or coded bits of the 210-bit codeword (robust informed). */
  erasedBits: number;
  /**
   * `log10` of `pValue`, which stays meaningful where `pValue` itself underflows to 0. The core
   * always sends it; optional so that reports written by hand (tests, fixtures) still type-check.
   */
  log10PValue?: number;
  /** Informed: RMS distance of the registered suspect to the original, % of the diagonal. */
  registrationRmsPercent?: number;
  /** Informed: share of the suspect that overlaps the original after registration. */
  overlap?: number;
  /** Informed: original vertices with no suspect surface near them. */
  erasedVertices?: number;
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
  requireBytes('bytes', bytes);
  requireString('name', name);
  const key = requireString('key', options.key);
  const message = optionalString('message', options.message);
  const scheme = optionalString('scheme', options.scheme);
  const original = options.original;
  const progress = coreProgress(options.onProgress);
  if (original !== undefined) {
    requireBytes('original.bytes', original.bytes);
    requireString('original.name', original.name);
  }
  const core = await loadCore();
  // Compressed glTF is decoded first (the core reads raw accessors only), suspect and
  // original alike, the way embedding decoded it.
  const s = (await plainInput({ bytes, name, siblings: options.siblings })).file;
  const o = original === undefined ? undefined : (await plainInput(original)).file;
  const json = guard(() =>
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
  return parseReport<ExtractReport>(json);
}

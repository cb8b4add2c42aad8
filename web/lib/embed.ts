// Marking a mesh file: the typed wrapper over the core's embedFile, which owns the wasm object's
// free() so callers only ever see plain bytes and a report.

import { guard, MeshmarkError } from './errors.js';
import { plainInput, takeOutputs } from './outputs.js';
import { extractFile } from './extract.js';
import { compressGltf, type Recompression } from './recompress.js';
import type { MeshFile } from './extract.js';
import { packFiles } from './siblings.js';
import { optionalNumber, optionalString, requireBytes, requireString } from './check.js';
import { loadCore } from './loader.js';
import { coreProgress, type OnProgress } from './progress.js';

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

/** For quantized glTF positions: the mark as read back from the written file. */
export interface QuantizationCheck {
  /** Bits per stored coordinate. */
  bits: number;
  /** Payload bits read wrong from the output alone. */
  blindBitErrors: number;
  /** Payload bits read wrong from the output against the input. */
  informedBitErrors: number;
  /** Whether the informed reading still detects the mark. */
  informedDetected: boolean;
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
  /** What the user should know about the output (decoded compression, weakening quantization). */
  warnings: string[];
  /** Present when glTF positions are stored quantized (`KHR_mesh_quantization`). */
  quantization?: QuantizationCheck;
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
  requireBytes('bytes', bytes);
  requireString('name', name);
  const key = requireString('key', options.key);
  const message = requireString('message', options.message);
  const strength = optionalNumber('strength', options.strength);
  const scheme = optionalString('scheme', options.scheme);
  const outputName = optionalString('outputName', options.outputName);
  const progress = coreProgress(options.onProgress);
  const plain = await plainInput({ bytes, name, siblings: options.siblings });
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
    if (files.length !== 1 || !/\.(glb|gltf)$/i.test(main.name)) {
      throw new MeshmarkError(
        'INVALID_ARGUMENT',
        're-compression needs a glTF output held in one file (a .glb, or a .gltf with its buffers inside)',
      );
    }
    main.bytes = await compressGltf(main.bytes, main.name, options.recompress);
    report.warnings.push(
      await recompressionCheck(main, options, { bytes, name, siblings: options.siblings }),
    );
  }
  return { bytes: main.bytes, files, report };
}

/** Reads the mark back from the re-compressed output and says how it fared. */
async function recompressionCheck(
  output: MeshFile,
  options: EmbedOptions,
  original: MeshFile,
): Promise<string> {
  const read = { key: options.key, message: options.message, scheme: options.scheme };
  const blind = await extractFile(output.bytes, output.name, read);
  const informed = await extractFile(output.bytes, output.name, { ...read, original });
  const how = options.recompress === 'draco' ? 'Draco (16-bit positions)' : 'meshopt';
  const errors = `${blind.bitErrors ?? 64} bit errors read alone, ${informed.bitErrors ?? 64} against the original`;
  return blind.bitErrors === 0 && informed.bitErrors === 0
    ? `re-compressed with ${how}; the mark reads back exactly (${errors})`
    : `re-compressed with ${how}, which weakened the mark: ${errors}${informed.detected ? '' : ', not detected'}; keep the uncompressed file for the strongest mark`;
}

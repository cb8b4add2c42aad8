// Many marked copies of one mesh, one per recipient: the file is read, partitioned and its
// spectral bases computed once (the core's PreparedModel), then each copy costs only the marking,
// the distortion measurement and the writing. Also the file names the copies get.

import { guard, MeshmarkError } from './errors.js';
import { compressionOf, decompressGltf } from './decompress.js';
import type { EmbedReport, EmbedResult } from './embed.js';
import type { MeshFile } from './extract.js';
import { packFiles } from './siblings.js';
import {
  optionalNumber,
  optionalString,
  parseReport,
  requireBytes,
  requireString,
} from './check.js';
import { loadCore } from './loader.js';

/** Called by the core as it works: `phase` is "spectra", "mark", "write" or "registration". */
export type ProgressCallback = (phase: string, done: number, total: number) => void;

/** How to prepare a file for marking copies. */
export interface PrepareOptions {
  /** Scheme name; omitted, the default scheme. */
  scheme?: string;
  /** Files the input refers to: a `.gltf`'s external `.bin` buffers, named as its URIs say. */
  siblings?: MeshFile[];
  /** Progress of the spectral work ("spectra", patches done of total). */
  progress?: ProgressCallback;
}

/** One copy to mark. */
export interface CopyOptions {
  /** Secret passphrase; the same one is needed to find the mark again. */
  key: string;
  /** `hex:` followed by 16 hex digits, or up to 8 bytes of UTF-8 text. */
  message: string;
  /** Scheme strength; omitted, the scheme picks its default. */
  strength?: number;
  /** Name of the main output file; rewritten external buffers are named after its stem. */
  outputName?: string;
  /** Progress of this copy ("mark", then "write"). */
  progress?: ProgressCallback;
}

/** A mesh file read once, ready to give any number of marked copies. Call `free()` when done. */
export interface PreparedFile {
  /** Scheme it was prepared for. */
  readonly scheme: string;
  /** Patches the mesh was split into. */
  readonly patches: number;
  /** Vertices after welding. */
  readonly weldedVertices: number;
  /** Notes that apply to every copy (e.g. a compressed input was decoded). */
  readonly warnings: readonly string[];
  /** Marks one copy; the same result as `embedFile` on the original file with these options. */
  embedCopy(options: CopyOptions): Promise<EmbedResult>;
  /** Releases the core's memory; the object is unusable afterwards. */
  free(): void;
}

/**
 * Reads and prepares a mesh file (OBJ, PLY, OFF, STL, GLB or glTF) for marking many copies: the
 * spectral work is done here, once, so each `embedCopy` is fast. Compressed glTF is decoded
 * first and the copies are written uncompressed, as `embedFile` does. Throws a
 * {@link MeshmarkError} for a bad file or option.
 *
 * @example
 * ```ts
 * import { readFile, writeFile } from 'node:fs/promises';
 * import { copyFileName, prepareFile, recipientMessage } from 'meshmark';
 *
 * const prepared = await prepareFile(await readFile('spot.obj'), 'spot.obj');
 * try {
 *   for (const id of ['alice', 'bob']) {
 *     const name = copyFileName('spot.obj', id);
 *     const message = await recipientMessage(id);
 *     const { bytes } = await prepared.embedCopy({ key: 'shop secret', message, outputName: name });
 *     await writeFile(name, bytes);
 *   }
 * } finally {
 *   prepared.free();
 * }
 * ```
 */
export async function prepareFile(
  bytes: Uint8Array,
  name: string,
  options: PrepareOptions = {},
): Promise<PreparedFile> {
  requireBytes('bytes', bytes);
  requireString('name', name);
  const scheme = optionalString('scheme', options.scheme);
  let input = bytes;
  let siblings = options.siblings;
  const warnings: string[] = [];
  const compressed = compressionOf(bytes, name);
  if (compressed.length > 0) {
    input = (await decompressGltf(bytes, name, siblings ?? [])).bytes;
    siblings = undefined;
    warnings.push(
      `the input was compressed (${compressed.join(', ')}); it was decoded and the marked file ` +
        'is written uncompressed (re-compressing would move the positions again and weaken the mark)',
    );
  }
  const packed = packFiles('siblings', siblings);
  const core = await loadCore();
  const model = guard(() => core.PreparedModel.fromFile(input, name, scheme, ...packed));
  try {
    guard(() => model.computeBases(options.progress));
  } catch (e) {
    model.free();
    throw e;
  }
  let freed = false;
  return {
    scheme: model.scheme,
    patches: model.patchCount,
    weldedVertices: model.weldedVertices,
    warnings,
    // async, so that a bad option or a core failure rejects rather than throws
    async embedCopy(copy: CopyOptions): Promise<EmbedResult> {
      if (freed) throw new MeshmarkError('INVALID_ARGUMENT', 'the prepared file was freed');
      const key = requireString('key', copy.key);
      const message = requireString('message', copy.message);
      const strength = optionalNumber('strength', copy.strength);
      const outputName = optionalString('outputName', copy.outputName);
      const out = guard(() => model.embedFile(key, message, strength, outputName, copy.progress));
      try {
        const report = parseReport<EmbedReport>(guard(() => out.report));
        report.warnings = [...warnings, ...report.warnings];
        const main = { bytes: guard(() => out.takeBytes()), name: out.mainName };
        const files: MeshFile[] = [main];
        for (let i = 0; i < out.extraCount; i++) {
          files.push({ name: out.extraName(i), bytes: guard(() => out.takeExtra(i)) });
        }
        return { bytes: main.bytes, files, report };
      } finally {
        out.free();
      }
    },
    free(): void {
      if (!freed) model.free();
      freed = true;
    },
  };
}

/**
 * A recipient id as part of a file name: letters, digits, `.`, `_` and `-` kept, every other
 * run of characters one `_`, no leading or trailing `.` or `_`, at most 64 characters. Different
 * ids can give the same name (`a b` and `a/b`); callers check for that.
 *
 * @example
 * ```ts
 * safeFileId('alice@example.com'); // 'alice_example.com'
 * safeFileId('../etc'); // 'etc'
 * ```
 */
export function safeFileId(id: string): string {
  return id
    .replace(/[^A-Za-z0-9._-]+/g, '_')
    .replace(/^[._]+|[._]+$/g, '')
    .slice(0, 64)
    .replace(/[._]+$/, '');
}

/**
 * The name of a recipient's copy: `<stem>.<safe id><ext>` (`spot.obj`, `alice` ->
 * `spot.alice.obj`). An id with nothing safe in it becomes `recipient`.
 *
 * @example
 * ```ts
 * copyFileName('scene.gltf', 'Bob Smith'); // 'scene.Bob_Smith.gltf' (its buffer: scene.Bob_Smith.bin)
 * ```
 */
export function copyFileName(inputName: string, id: string): string {
  const base = inputName.slice(inputName.lastIndexOf('/') + 1);
  const dot = base.lastIndexOf('.');
  const [stem, ext] = dot > 0 ? [base.slice(0, dot), base.slice(dot)] : [base, ''];
  return `${stem}.${safeFileId(id) || 'recipient'}${ext}`;
}

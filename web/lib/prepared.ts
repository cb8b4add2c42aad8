// A mesh read and partitioned once, for many operations: one marked copy per recipient with the
// spectral work done once, or many suspects read against it as the original. The typed class
// over the core's PreparedModel; it owns the wasm object until dispose().

import type { PreparedModel } from '../wasm/meshmark.js';
import { coreMesh, type IndexArray, type PositionArray } from './arrays.js';
import { checkFile, markOptions, optionalString, readOptions } from './check.js';
import { plainInput } from './decompress.js';
import { notMarkable, withFormat, type ForeignFormat } from './formats/index.js';
import type { EmbedResult } from './embed.js';
import { guard, MeshmarkError } from './errors.js';
import { loadCore, type Core } from './loader.js';
import { packFiles, type MeshFile } from './mesh-file.js';
import { coreProgress, type OnProgress } from './progress.js';
import { recipientMessageWith } from './recipients.js';
import type { EmbedReport, ExtractReport } from './reports.js';
import { coreReport, takeOutputs, takePositions } from './results.js';

/** How to prepare a file. */
export interface PrepareOptions {
  /** Scheme name; omitted, the default scheme. Every operation on the model uses it. */
  scheme?: string;
  /** Files the input refers to: a `.gltf`'s external `.bin` buffers, named as its URIs say. */
  siblings?: MeshFile[];
}

/**
 * One marked copy: what {@link embedFile} takes, less what preparing fixed. Give `message`, or
 * `recipient` for a recipient's copy: their own message if the recipient has one, else the
 * payload derived from the passphrase and the id ({@link recipientMessage}), which is what
 * tracing names collusion-safely.
 */
export type PreparedEmbedOptions = PreparedMarkOptions &
  (
    | { message: string; recipient?: undefined }
    | { recipient: string | { id: string; message?: string }; message?: undefined }
  );

/** What every marked copy of a prepared mesh takes besides its message. */
export interface PreparedMarkOptions {
  key: string;
  strength?: number;
  /** Name of the main output file (default `<input stem>.marked.<ext>`). */
  outputName?: string;
  onProgress?: OnProgress;
}

/** One reading against the prepared model, or of it. */
export interface PreparedExtractOptions {
  key: string;
  /** The message expected; the report then counts `bitErrors`. */
  message?: string;
  /** Files the suspect refers to: a `.gltf`'s external `.bin` buffers. */
  siblings?: MeshFile[];
  onProgress?: OnProgress;
}

type CoreModel = PreparedModel;

/**
 * A mesh file read, welded and partitioned once (see {@link prepareFile}). The first operation
 * computes the patch bases (most of an embed's time); later ones reuse them. Call `dispose()`
 * when done: the model holds the mesh and its bases in wasm memory.
 */
export class PreparedMesh {
  #model: CoreModel | undefined;
  readonly #warnings: string[];
  readonly #core: Core;
  readonly #foreign: ForeignFormat | undefined;

  /** @internal Use {@link prepareFile} or {@link prepareMesh}. */
  constructor(model: CoreModel, warnings: string[], core: Core, foreign?: ForeignFormat) {
    this.#foreign = foreign;
    this.#model = model;
    this.#warnings = warnings;
    this.#core = core;
  }

  /** The checked key, strength and message (a recipient's, when `recipient` is given). */
  #mark(options: PreparedEmbedOptions): { key: string; message: string; strength?: number } {
    if (options.recipient === undefined) return markOptions(options);
    if (options.message !== undefined) {
      throw new MeshmarkError('INVALID_ARGUMENT', 'give message or recipient, not both');
    }
    const { key, strength } = markOptions({ ...options, message: '' });
    return { key, strength, message: recipientMessageWith(this.#core, key, options.recipient) };
  }

  #live(): CoreModel {
    if (this.#model === undefined) {
      throw new MeshmarkError('INVALID_ARGUMENT', 'this prepared mesh was disposed');
    }
    return this.#model;
  }

  /** The scheme every operation uses. */
  get scheme(): string {
    return this.#live().scheme;
  }

  /** Patches the mesh was split into. */
  get patches(): number {
    return this.#live().patchCount;
  }

  /** Vertices after welding coincident positions. */
  get weldedVertices(): number {
    return this.#live().weldedVertices;
  }

  /**
   * Computes the patch bases now (else the first operation does), reporting `"spectra"`
   * progress: lets an app pay the wait up front, with a progress bar.
   *
   * @example
   * ```ts
   * prepared.computeBases((p) => bar.update(p.done / p.total));
   * ```
   */
  computeBases(onProgress?: OnProgress): void {
    const progress = coreProgress(onProgress);
    const model = this.#live();
    guard(() => model.computeBases(progress));
  }

  /**
   * Marks one copy of the prepared file, as {@link embedFile} would (same bytes for the same
   * key, message and strength), in the file's format.
   *
   * @example
   * ```ts
   * const { bytes, report } = prepared.embedFile({ key, message: 'owner' });
   * const copy = prepared.embedFile({ key, recipient: 'buyer42' }); // the derived payload
   * ```
   */
  embedFile(options: PreparedEmbedOptions): EmbedResult {
    const { key, message, strength } = this.#mark(options);
    const outputName = optionalString('outputName', options.outputName);
    const progress = coreProgress(options.onProgress);
    // Read from FBX, USD, COLLADA, 3DS or AMF: there is no file of that format to write.
    if (this.#foreign !== undefined) throw notMarkable(this.#foreign);
    const model = this.#live();
    const out = guard(() => model.embedFile(key, message, strength, outputName, progress));
    const { files, report } = takeOutputs(out, this.#warnings);
    return { bytes: files[0]?.bytes ?? new Uint8Array(), files, report };
  }

  /**
   * Marks one copy and returns its positions only (x, y, z per input vertex, input order), as
   * doubles: for a caller that writes the file itself.
   *
   * @example
   * ```ts
   * const { positions } = prepared.embedPositions({ key, message: 'buyer42' });
   * ```
   */
  embedPositions(options: PreparedEmbedOptions): {
    positions: Float64Array;
    report: EmbedReport;
  } {
    const { key, message, strength } = this.#mark(options);
    const progress = coreProgress(options.onProgress);
    const model = this.#live();
    return takePositions(guard(() => model.embedPositions(key, message, strength, progress)));
  }

  /**
   * Reads a suspect file against the prepared mesh as the original (informed extraction). A
   * Draco- or meshopt-compressed glTF suspect is decoded first.
   *
   * @example
   * ```ts
   * const report = await prepared.extractFile(found, 'found.glb', { key });
   * ```
   */
  async extractFile(
    bytes: Uint8Array,
    name: string,
    options: PreparedExtractOptions,
  ): Promise<ExtractReport> {
    checkFile(bytes, name);
    const { key, message } = readOptions(options);
    const progress = coreProgress(options.onProgress);
    const { file } = await plainInput({ bytes, name, siblings: options.siblings });
    const packed = packFiles('siblings', file.siblings);
    const model = this.#live();
    const report = coreReport<ExtractReport>(() =>
      model.extractFile(file.bytes, name, key, message, ...packed, progress),
    );
    return withFormat(report, bytes, name);
  }

  /**
   * Reads a suspect given as arrays against the prepared mesh as the original.
   *
   * @example
   * ```ts
   * const report = prepared.extractPositions(positions, indices, { key });
   * ```
   */
  extractPositions(
    positions: PositionArray,
    indices: IndexArray,
    options: Omit<PreparedExtractOptions, 'siblings'>,
  ): ExtractReport {
    const mesh = coreMesh('positions', positions, indices);
    const { key, message } = readOptions(options);
    const progress = coreProgress(options.onProgress);
    const model = this.#live();
    return coreReport<ExtractReport>(() =>
      model.extractMesh(mesh.positions, mesh.indices, key, message, progress),
    );
  }

  /**
   * Reads the prepared mesh itself as a suspect, blind (no original).
   *
   * @example
   * ```ts
   * const report = (await prepareFile(found, 'found.obj')).extractBlind({ key });
   * ```
   */
  extractBlind(options: Omit<PreparedExtractOptions, 'siblings'>): ExtractReport {
    const { key, message } = readOptions(options);
    const progress = coreProgress(options.onProgress);
    const model = this.#live();
    return coreReport<ExtractReport>(() => model.extractBlind(key, message, progress));
  }

  /**
   * Frees the wasm memory; any later call throws `INVALID_ARGUMENT`. Safe to call twice.
   *
   * @example
   * ```ts
   * try { prepared.embedFile({ key, message }); } finally { prepared.dispose(); }
   * ```
   */
  dispose(): void {
    this.#model?.free();
    this.#model = undefined;
  }
}

/**
 * Reads and partitions a mesh file once, for marking many copies (one per recipient: each
 * after the first skips the spectral work, which is most of an embed) or reading many suspects
 * against it. Draco- or meshopt-compressed glTF is decoded first, and each copy is written
 * uncompressed, as {@link embedFile} does.
 *
 * @example
 * ```ts
 * import { readFile, writeFile } from 'node:fs/promises';
 * import { prepareFile } from 'meshmark';
 *
 * const prepared = await prepareFile(await readFile('duck.glb'), 'duck.glb');
 * try {
 *   for (const buyer of ['alice', 'bob', 'carol']) {
 *     // Each copy carries the payload derived from the passphrase and the buyer's id.
 *     const { bytes } = prepared.embedFile({ key: 'secret', recipient: buyer });
 *     await writeFile(`duck.${buyer}.glb`, bytes);
 *   }
 * } finally {
 *   prepared.dispose();
 * }
 * ```
 */
export async function prepareFile(
  bytes: Uint8Array,
  name: string,
  options: PrepareOptions = {},
): Promise<PreparedMesh> {
  checkFile(bytes, name);
  const scheme = optionalString('scheme', options.scheme);
  const { file, warnings, foreign } = await plainInput({
    bytes,
    name,
    siblings: options.siblings,
  });
  const packed = packFiles('siblings', file.siblings);
  const core = await loadCore();
  return new PreparedMesh(
    guard(() => core.PreparedModel.fromFile(file.bytes, file.name, scheme, ...packed)),
    warnings,
    core,
    foreign,
  );
}

/**
 * Partitions a mesh given as typed arrays once (see {@link prepareFile}); `embedFile` then has
 * no file to write, use `embedPositions`.
 *
 * @example
 * ```ts
 * const prepared = await prepareMesh(positions, indices);
 * const { positions: marked } = prepared.embedPositions({ key: 'secret', message: 'buyer42' });
 * ```
 */
export async function prepareMesh(
  positions: PositionArray,
  indices: IndexArray,
  options: Omit<PrepareOptions, 'siblings'> = {},
): Promise<PreparedMesh> {
  const mesh = coreMesh('positions', positions, indices);
  const scheme = optionalString('scheme', options.scheme);
  const core = await loadCore();
  return new PreparedMesh(
    guard(() => core.PreparedModel.fromMesh(mesh.positions, mesh.indices, scheme)),
    [],
    core,
  );
}

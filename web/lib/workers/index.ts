// meshmark off the caller's thread: createMeshmarkWorker() runs embeds and extractions in Web
// Workers (browsers) or worker_threads (Node), so a viewer's main thread never blocks; with
// several workers one operation's patch bases are solved in parallel, with the same bits.

import { checkFile, markOptions, optionalString, readOptions } from '../check.js';
import type { EmbedOptions, EmbedResult } from '../embed.js';
import { MeshmarkError } from '../errors.js';
import type { ExtractOptions } from '../extract.js';
import type { WasmSource } from '../loader.js';
import { coreProgress, type OnProgress } from '../progress.js';
import type { EmbedReport, ExtractReport } from '../reports.js';
import { collect, requireArray, siblingsOf, wasmFor } from './args.js';
import { Pool } from './pool.js';
import type { TracedReport, TraceFileOptions } from '../trace.js';
import { traceRequest } from '../trace.js';
import type { Action, ActionResult, MeshSource, TraceRequest } from './protocol.js';

/** How to start the workers. */
export interface MeshmarkWorkerOptions {
  /**
   * Workers to start (each with its own wasm instance and memory), default 1. With more than
   * one, each operation's spectral work (the patch bases) is shared over all of them; the
   * result is bit-identical to a single thread's.
   */
  workers?: number;
  /** Where each worker loads the core from (as for `ready`); default: next to the library. */
  wasm?: WasmSource;
  /** The worker script, if a bundler or host put it somewhere else; default `./worker.js`. */
  workerUrl?: URL;
}

/** What every call on a worker also takes. */
export interface WorkerCallOptions {
  /** Called on the caller's thread as the work advances, with `{ phase, done, total }`. */
  onProgress?: OnProgress;
  /**
   * Aborting rejects the call with a MeshmarkError of code `'ABORTED'`; the workers running it
   * are terminated and replaced, so later calls work as before.
   */
  signal?: AbortSignal;
  /**
   * Whether input typed arrays are transferred to the worker (default `true`): an array that
   * spans its whole ArrayBuffer is then detached (length 0) in the caller; a view into a larger
   * buffer is always copied. `false` copies everything and leaves the caller's arrays intact.
   */
  transfer?: boolean;
}

/** Marking a mesh given as arrays. */
export interface PositionsEmbedOptions {
  key: string;
  message: string;
  strength?: number;
  scheme?: string;
}

/** A mesh as flat arrays: x, y, z per vertex and three vertex indices per triangle. */
export interface MeshArrays {
  positions: Float64Array;
  indices: Uint32Array;
}

/** Marked positions (same vertices, same order) and what marking did (`format` is empty). */
export interface PositionsEmbedResult {
  positions: Float64Array;
  report: EmbedReport;
}

/** Reading a mark from a mesh given as arrays; with `original`, informed. */
export interface PositionsExtractOptions {
  key: string;
  message?: string;
  scheme?: string;
  original?: MeshArrays;
}

/** A pool of meshmark workers; every call returns a promise and leaves the caller's thread free. */
export interface MeshmarkWorker {
  /** How many workers the pool runs. */
  readonly workers: number;
  /** As the library's `embedFile`, in the pool. */
  embedFile(
    bytes: Uint8Array,
    name: string,
    options: EmbedOptions & WorkerCallOptions,
  ): Promise<EmbedResult>;
  /** As the library's `extractFile`, in the pool (informed when `options.original` is given). */
  extractFile(
    bytes: Uint8Array,
    name: string,
    options: ExtractOptions & WorkerCallOptions,
  ): Promise<ExtractReport>;
  /**
   * As the library's `traceFile`, in the pool: reads the suspect (informed when
   * `options.original` is given) and traces `options.recipients` against the read, in the
   * worker; the extraction report with its `trace`.
   */
  traceFile(
    bytes: Uint8Array,
    name: string,
    options: TraceFileOptions & WorkerCallOptions,
  ): Promise<TracedReport>;
  /** Marks a mesh given as arrays; returns its new positions. */
  embedPositions(
    positions: Float64Array,
    indices: Uint32Array,
    options: PositionsEmbedOptions & WorkerCallOptions,
  ): Promise<PositionsEmbedResult>;
  /** Reads a mark from a mesh given as arrays, blind or against `options.original`. */
  extractPositions(
    positions: Float64Array,
    indices: Uint32Array,
    options: PositionsExtractOptions & WorkerCallOptions,
  ): Promise<ExtractReport>;
  /**
   * Starts every worker and loads its core now rather than on the first call (optional): lets
   * an app pay the start-up while the user is still choosing a file.
   */
  ready(): Promise<void>;
  /** Stops every worker; calls still waiting, and later ones, reject with code `'ABORTED'`. */
  terminate(): void;
}

/**
 * Starts a pool of meshmark workers (lazily, on first call) for a main thread that must never
 * block. Calls run one at a time in the pool; with `workers > 1` each one's patch bases are
 * solved by every worker at once. Input typed arrays are transferred unless `transfer: false`.
 * Call `terminate()` when done (in Node an idle pool does not keep the process alive).
 *
 * @example
 * ```ts
 * import { createMeshmarkWorker } from 'meshmark';
 *
 * const pool = createMeshmarkWorker({ workers: 2 });
 * const abort = new AbortController();
 * const { bytes, report } = await pool.embedFile(fileBytes, 'bunny.obj', {
 *   key: 'correct horse battery staple',
 *   message: 'buyer42',
 *   onProgress: ({ phase, done, total }) => console.log(phase, done, total),
 *   signal: abort.signal,
 * });
 * pool.terminate();
 * ```
 */
export function createMeshmarkWorker(options: MeshmarkWorkerOptions = {}): MeshmarkWorker {
  const size = options.workers ?? 1;
  if (!Number.isInteger(size) || size < 1) {
    throw new MeshmarkError('INVALID_ARGUMENT', 'workers must be a whole number of at least 1');
  }
  if (options.workerUrl !== undefined && !(options.workerUrl instanceof URL)) {
    throw new MeshmarkError('INVALID_ARGUMENT', 'workerUrl must be a URL');
  }
  const pool = new Pool({ size, workerUrl: options.workerUrl, wasm: wasmFor(options.wasm) });

  const run = async (
    source: MeshSource,
    scheme: string | undefined,
    action: Action,
    transfer: ArrayBuffer[],
    call: WorkerCallOptions,
  ): Promise<ActionResult> =>
    (await pool.call(
      { op: 'run', source, scheme, action, share: false },
      transfer,
      coreProgress(call.onProgress),
      call.signal,
    )) as ActionResult;

  /** An extraction of a file in the pool, blind or informed, tracing `trace` when given. */
  const readFile = async (
    bytes: Uint8Array,
    name: string,
    opts: ExtractOptions & WorkerCallOptions,
    trace?: TraceRequest,
  ): Promise<Extract<ActionResult, { kind: 'extract' }>> => {
    checkFile(bytes, name);
    const { key, message } = readOptions(opts);
    const scheme = optionalString('scheme', opts.scheme);
    const siblings = siblingsOf('siblings', opts.siblings);
    const original = opts.original;
    let result: ActionResult;
    if (original === undefined) {
      const transfer = collect(opts.transfer, [bytes, ...(siblings ?? []).map((f) => f.bytes)]);
      const source: MeshSource = { kind: 'file', bytes, name, siblings };
      result = await run(
        source,
        scheme,
        { kind: 'extractBlind', key, message, trace },
        transfer,
        opts,
      );
    } else {
      // Informed: the original is the prepared model (its bases are the spectral work).
      checkFile(original.bytes, original.name, 'original.');
      const o = {
        bytes: original.bytes,
        name: original.name,
        siblings: siblingsOf('original.siblings', original.siblings),
      };
      const transfer = collect(opts.transfer, [
        bytes,
        o.bytes,
        ...[...(siblings ?? []), ...(o.siblings ?? [])].map((f) => f.bytes),
      ]);
      const action: Action = {
        kind: 'extractFile',
        suspect: bytes,
        name,
        siblings,
        key,
        message,
        trace,
      };
      result = await run({ kind: 'file', ...o }, scheme, action, transfer, opts);
    }
    if (result.kind !== 'extract') throw new MeshmarkError('INTERNAL', 'unexpected worker reply');
    return result;
  };

  return {
    workers: size,

    async embedFile(bytes, name, opts) {
      checkFile(bytes, name);
      const { key, message, strength } = markOptions(opts);
      const scheme = optionalString('scheme', opts.scheme);
      const outputName = optionalString('outputName', opts.outputName);
      const siblings = siblingsOf('siblings', opts.siblings);
      const transfer = collect(opts.transfer, [bytes, ...(siblings ?? []).map((f) => f.bytes)]);
      if (opts.recompress !== undefined) {
        // Re-compression and its read-back check live in the library's embedFile: run it whole
        // in one worker (its bases are not shared).
        const plain = {
          key,
          message,
          strength,
          scheme,
          outputName,
          siblings,
          recompress: opts.recompress,
        };
        return (await pool.call(
          { op: 'embedWhole', bytes, name, options: plain },
          transfer,
          coreProgress(opts.onProgress),
          opts.signal,
        )) as EmbedResult;
      }
      const result = await run(
        { kind: 'file', bytes, name, siblings },
        scheme,
        { kind: 'embedFile', key, message, strength, outputName },
        transfer,
        opts,
      );
      if (result.kind !== 'embedFile')
        throw new MeshmarkError('INTERNAL', 'unexpected worker reply');
      const main = result.files[0];
      if (main === undefined) throw new MeshmarkError('INTERNAL', 'the worker returned no file');
      return { bytes: main.bytes, files: result.files, report: result.report };
    },

    async extractFile(bytes, name, opts) {
      return (await readFile(bytes, name, opts)).report;
    },

    async traceFile(bytes, name, opts) {
      const trace = traceRequest(opts.recipients, opts.level);
      const result = await readFile(bytes, name, opts, trace);
      if (result.trace === undefined)
        throw new MeshmarkError('INTERNAL', 'the worker did not trace');
      return { ...result.report, trace: result.trace };
    },

    async embedPositions(positions, indices, opts) {
      requireArray('positions', positions, Float64Array);
      requireArray('indices', indices, Uint32Array);
      const { key, message, strength } = markOptions(opts);
      const scheme = optionalString('scheme', opts.scheme);
      const result = await run(
        { kind: 'mesh', positions, indices },
        scheme,
        { kind: 'embedPositions', key, message, strength },
        collect(opts.transfer, [positions, indices]),
        opts,
      );
      if (result.kind !== 'embedPositions') {
        throw new MeshmarkError('INTERNAL', 'unexpected worker reply');
      }
      return { positions: result.positions, report: result.report };
    },

    async extractPositions(positions, indices, opts) {
      requireArray('positions', positions, Float64Array);
      requireArray('indices', indices, Uint32Array);
      const { key, message } = readOptions(opts);
      const scheme = optionalString('scheme', opts.scheme);
      const original = opts.original;
      let result: ActionResult;
      if (original === undefined) {
        const transfer = collect(opts.transfer, [positions, indices]);
        const source: MeshSource = { kind: 'mesh', positions, indices };
        result = await run(source, scheme, { kind: 'extractBlind', key, message }, transfer, opts);
      } else {
        const o: MeshSource = {
          kind: 'mesh',
          positions: requireArray('original.positions', original.positions, Float64Array),
          indices: requireArray('original.indices', original.indices, Uint32Array),
        };
        const transfer = collect(opts.transfer, [positions, indices, o.positions, o.indices]);
        const action: Action = { kind: 'extractMesh', positions, indices, key, message };
        result = await run(o, scheme, action, transfer, opts);
      }
      if (result.kind !== 'extract') throw new MeshmarkError('INTERNAL', 'unexpected worker reply');
      return result.report;
    },

    ready: () => pool.start(),
    terminate: () => pool.terminate(),
  };
}

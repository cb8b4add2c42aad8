// The messages between a pool (the caller's thread) and its workers, the same in browsers (Web
// Workers) and Node (worker_threads). Every request carries an id; a worker answers each with
// one `done` or `failed` reply, and may send `progress` and `jobs` messages for it before that.

import type { WasmSource } from '../loader.js';
import type { MeshFile } from '../mesh-file.js';
import type { Recipient } from '../recipients.js';
import type { EmbedReport, ExtractReport } from '../reports.js';
import type { TraceReport } from '../trace.js';

/** A recipients list to trace against what an extraction read. */
export interface TraceRequest {
  recipients: Recipient[];
  level?: number;
}

/** A mesh to prepare: a file (with its siblings) or flat arrays. */
export type MeshSource =
  | { kind: 'file'; bytes: Uint8Array; name: string; siblings?: MeshFile[] }
  | { kind: 'mesh'; positions: Float64Array; indices: Uint32Array };

/** What to do with the prepared mesh once its bases are in. */
export type Action =
  | {
      kind: 'embedFile';
      key: string;
      message: string;
      strength?: number;
      outputName?: string;
    }
  | { kind: 'embedPositions'; key: string; message: string; strength?: number }
  | { kind: 'extractBlind'; key: string; message?: string; trace?: TraceRequest }
  | {
      kind: 'extractFile';
      suspect: Uint8Array;
      name: string;
      siblings?: MeshFile[];
      key: string;
      message?: string;
      trace?: TraceRequest;
    }
  | {
      kind: 'extractMesh';
      positions: Float64Array;
      indices: Uint32Array;
      key: string;
      message?: string;
      trace?: TraceRequest;
    };

/** What each action answers with. */
export type ActionResult =
  | { kind: 'embedFile'; files: MeshFile[]; report: EmbedReport }
  | { kind: 'embedPositions'; positions: Float64Array; report: EmbedReport }
  | { kind: 'extract'; report: ExtractReport; trace?: TraceReport };

/** Caller → worker. */
export type Request =
  /** First message: load the core (from `wasm`, or the default source). */
  | { op: 'init'; id: number; wasm?: Exclude<WasmSource, Response | URL> }
  /**
   * Prepare `source` for `scheme` and run `action`. With `share`, the worker first sends the
   * patch jobs (a `jobs` message) and waits for a `bases` message with every solved basis.
   */
  | { op: 'run'; id: number; source: MeshSource; scheme?: string; action: Action; share: boolean }
  /** The bases for a `run` that shared its jobs, in any order. */
  | { op: 'bases'; id: number; bases: { patch: number; basis: Float64Array }[] }
  /** Solve one patch job (from another worker's `jobs`). */
  | { op: 'solve'; id: number; job: Uint32Array }
  /** Run the library's own embedFile here (options it alone handles, e.g. `recompress`). */
  | { op: 'embedWhole'; id: number; bytes: Uint8Array; name: string; options: unknown };

/** Worker → caller. */
export type Reply =
  | { type: 'progress'; id: number; phase: string; done: number; total: number }
  | { type: 'jobs'; id: number; jobs: Uint32Array[] }
  | { type: 'done'; id: number; result: unknown }
  | { type: 'failed'; id: number; code: string; message: string };

// The messages between the page and a core worker: one request type per operation, and replies
// that carry either the result or a MeshmarkError's code and message (errors do not cross
// postMessage as classes).

import type {
  EmbedOptions,
  EmbedReport,
  ErrorCode,
  ExtractOptions,
  ExtractReport,
} from '../lib/index.js';

export type WorkerRequest =
  | { id: number; op: 'embed'; bytes: Uint8Array; name: string; options: EmbedOptions }
  | { id: number; op: 'extract'; bytes: Uint8Array; name: string; options: ExtractOptions }
  | { id: number; op: 'version' };

/** What each operation returns; `seconds` is the core's time, measured inside the worker. */
export interface Results {
  embed: { bytes: Uint8Array; report: EmbedReport; seconds: number };
  extract: { report: ExtractReport; seconds: number };
  version: { version: string };
}

export type WorkerReply =
  | { id: number; ok: true; result: Results[keyof Results] }
  | { id: number; ok: false; code: ErrorCode; message: string };

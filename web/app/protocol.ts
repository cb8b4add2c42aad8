// The messages between the page and a core worker: one request type per operation, and replies
// that carry either the result or a MeshmarkError's code and message (errors do not cross
// postMessage as classes).

import type {
  AttackReport,
  AttackSpec,
  EmbedOptions,
  EmbedReport,
  ErrorCode,
  ExtractOptions,
  ExtractReport,
  MeshFile,
  TraceReport,
} from '../lib/index.js';

/** A request to a core worker; `id` pairs it with its reply. */
export type WorkerRequest =
  | {
      id: number;
      op: 'embed';
      bytes: Uint8Array;
      name: string;
      options: EmbedOptions;
      /** Files the model refers to (a .gltf's .bin buffers), dropped with it. */
      siblings: MeshFile[];
    }
  | {
      id: number;
      op: 'extract';
      bytes: Uint8Array;
      name: string;
      options: ExtractOptions;
      /** Files the suspect and the original refer to (a .gltf's .bin buffers). */
      siblings: MeshFile[];
      originalSiblings: MeshFile[];
      /** A recipients list (CSV or batch manifest text) to trace against the read. */
      recipients?: string;
    }
  | { id: number; op: 'version' }
  | { id: number; op: 'suite' }
  | ({ id: number; op: 'attackRead' } & AttackRead);

/**
 * One step of the robustness report: attack the marked file, then read the mark back against
 * the original (informed) and, when asked, from the attacked copy alone (blind).
 */
export interface AttackRead {
  bytes: Uint8Array;
  name: string;
  attack: string;
  level: number;
  seed: number;
  key: string;
  message: string;
  original: { bytes: Uint8Array; name: string };
  blind: boolean;
}

/** What each operation returns; `seconds` is the core's time, measured inside the worker. */
export interface Results {
  /** `extra`: files written besides the main one (a .gltf's rewritten buffers). */
  embed: { bytes: Uint8Array; extra: MeshFile[]; report: EmbedReport; seconds: number };
  /** `trace`: with a recipients list, who of it the copy names. */
  extract: { report: ExtractReport; trace?: TraceReport; seconds: number };
  version: { version: string };
  suite: { suite: AttackSpec[] };
  attackRead: {
    attack: AttackReport;
    informed: ExtractReport;
    blind?: ExtractReport;
    seconds: number;
  };
}

/** A core worker's answer to the request with the same `id`. */
export type WorkerReply =
  | { id: number; ok: true; result: Results[keyof Results] }
  | { id: number; ok: false; code: ErrorCode; message: string };

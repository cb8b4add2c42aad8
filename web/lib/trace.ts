// Tracing: which recipients of a list a suspect's mark names. The typed wrapper over the core's
// traceRecipients: every recipient's codeword is tested against the soft evidence of a read (no
// decoding first), and named only when its bound times the size of the list is at most the
// false-accusation level, so no innocent is named whatever other buyers' copies were combined.

import { MeshmarkError } from './errors.js';
import { extractFile, type ExtractOptions } from './extract.js';
import { loadCore, type Core } from './loader.js';
import type { ExtractReport } from './reports.js';
import { coreReport } from './results.js';
import { ownMessage, type Recipient } from './recipients.js';

/** The chance of naming any innocent of the list that tracing allows by default. */
export const FALSE_ACCUSATION = 1e-6;

/** What tracing found for one recipient (field names as in the CLI's JSON). */
export interface RecipientTrace {
  /** The recipient's id. */
  id: string;
  /** Their payload, 16 lowercase hex digits. */
  payload: string;
  /** Whether the payload is derived from the id (collusion-safe) or a message of their own. */
  derived: boolean;
  /** Their codeword's score against the evidence. */
  score: number;
  /**
   * Bound on the chance that this recipient scores this high while innocent (a Chernoff bound
   * over uniform payloads, exact on the code's trellis; derived payloads), or while the file
   * holds no mark of theirs under this key (own messages).
   */
  pValue: number;
  /** `log10` of `pValue`, meaningful where it underflows. */
  log10PValue: number;
  /** `pValue` times the number of recipients (at most 1): the bound over the whole list. */
  listPValue: number;
  /** Whether the evidence names this recipient (`listPValue` at most the bound, and no note). */
  named: boolean;
  /** Why a recipient whose bound passed is not named (own messages read inexactly or blended). */
  note?: string;
}

/** What tracing a list found (field names as in the CLI's JSON). */
export interface TraceReport {
  /** The read the evidence came from. */
  evidence: 'informed' | 'blind';
  /** Recipients tested. */
  recipients: number;
  /** The chance that any innocent of the list is named is at most this (default 1e-6). */
  falseAccusationBound: number;
  /** Ids of the recipients named, most certain first: colluders when several. */
  named: string[];
  /** Every recipient, most certain first. */
  results: RecipientTrace[];
  /** What the user should know (e.g. that own messages are not collusion-safe). */
  warnings: string[];
}

/** An extraction report with the trace of a recipients list against it. */
export type TracedReport = ExtractReport & { trace: TraceReport };

/** How to trace a list. */
export interface TraceOptions {
  /** The passphrase the copies were marked with (the one the report was read under). */
  key: string;
  /** The false-accusation bound over the list, in (0, 1); default {@link FALSE_ACCUSATION}. */
  level?: number;
}

/**
 * A list and level checked before any work (the core checks the rest: empty list, repeated
 * ids): the recipients as plain `{ id, message? }` objects, which also cross to a worker.
 */
export function traceRequest(
  recipients: unknown,
  level: unknown,
): { recipients: Recipient[]; level?: number } {
  if (!Array.isArray(recipients)) {
    throw new MeshmarkError('INVALID_ARGUMENT', 'recipients must be an array of { id, message? }');
  }
  const list = recipients.map((r: Recipient) => {
    if (r === null || typeof r !== 'object' || typeof r.id !== 'string') {
      throw new MeshmarkError('INVALID_ARGUMENT', 'every recipient needs a string id');
    }
    const message = ownMessage(r.message);
    return message === undefined ? { id: r.id, line: r.line } : { id: r.id, message, line: r.line };
  });
  if (level !== undefined && (typeof level !== 'number' || !(level > 0 && level < 1))) {
    throw new MeshmarkError('INVALID_ARGUMENT', 'level must be a number in (0, 1)');
  }
  return level === undefined ? { recipients: list } : { recipients: list, level };
}

/** {@link traceReport} on a loaded core (the worker side, which holds one already). */
export function traceWith(
  core: Core,
  report: ExtractReport,
  recipients: readonly Recipient[],
  options: TraceOptions,
): TraceReport {
  if (typeof options.key !== 'string') {
    throw new MeshmarkError('INVALID_ARGUMENT', 'key must be a string');
  }
  const checked = traceRequest(recipients, options.level);
  const list = JSON.stringify(checked.recipients.map(({ id, message }) => ({ id, message })));
  return coreReport<TraceReport>(() =>
    core.traceRecipients(JSON.stringify(report), options.key, list, checked.level),
  );
}

/**
 * Tests every recipient of a list against an extraction report's soft evidence (the report of
 * {@link extractFile} or any other read, robust scheme, under the same key). A recipient is named
 * when their bound times the list's size is at most `options.level` (1e-6): the chance that any
 * innocent on the list is named is then at most that, whatever other buyers' marks the file
 * holds. Several names mean combined copies (colluders). Recipients with an own message are
 * named only when the file reads it exactly and no two others' messages blend into it.
 *
 * @example
 * ```ts
 * const report = await extractFile(found, 'found.obj', { key, original });
 * const trace = await traceReport(report, await parseRecipients(csvText), { key });
 * console.log(trace.named); // e.g. ['buyer0123']
 * ```
 */
export async function traceReport(
  report: ExtractReport,
  recipients: readonly Recipient[],
  options: TraceOptions,
): Promise<TraceReport> {
  return traceWith(await loadCore(), report, recipients, options);
}

/** Looking for a mark and tracing a list: {@link ExtractOptions} plus the list. */
export interface TraceFileOptions extends ExtractOptions, Omit<TraceOptions, 'key'> {
  /** The recipients the copies were made for ({@link parseRecipients} reads CSV and manifests). */
  recipients: readonly Recipient[];
}

/**
 * Reads a suspect file as {@link extractFile} does (blind, or informed with `options.original`)
 * and traces `options.recipients` against what it read: the extraction report with a `trace`
 * ({@link TraceReport}). `options.message` is not needed (each recipient's own message, if any,
 * is in the list).
 *
 * @example
 * ```ts
 * import { readFile } from 'node:fs/promises';
 * import { parseRecipients, traceFile } from 'meshmark';
 *
 * const key = 'shop passphrase';
 * const recipients = await parseRecipients(await readFile('copies/recipients.json', 'utf8'), { key });
 * const found = await traceFile(await readFile('leak.obj'), 'leak.obj', {
 *   key,
 *   original: { bytes: await readFile('model.obj'), name: 'model.obj' },
 *   recipients,
 * });
 * if (found.trace.named.length > 0) console.log(`leaked by ${found.trace.named.join(' and ')}`);
 * ```
 */
export async function traceFile(
  bytes: Uint8Array,
  name: string,
  options: TraceFileOptions,
): Promise<TracedReport> {
  traceRequest(options.recipients, options.level); // checked before the (long) read
  const report = await extractFile(bytes, name, options);
  const trace = await traceReport(report, options.recipients, options);
  return { ...report, trace };
}

// Progress reports from the core, as one typed event object: the callback shape every wrapper's
// `onProgress` option takes, and its translation into the core's (phase, done, total) callback.

import { MeshmarkError } from './errors.js';

/**
 * One progress event. `phase` is `"spectra"` (patch bases computed, the long part: `done` of
 * `total` patches), `"mark"`, `"write"` or `"registration"`; `done ≤ total` within a phase.
 */
export interface Progress {
  phase: string;
  done: number;
  total: number;
}

/** A progress callback; what it throws is dropped (it cannot abort the core mid-computation). */
export type OnProgress = (p: Progress) => void;

/** The core's callback type. */
export type CoreProgress = (phase: string, done: number, total: number) => void;

/**
 * Checks an `onProgress` option and adapts it to the core's callback (undefined stays undefined,
 * so the core skips the reporting).
 *
 * @example
 * ```ts
 * core.embedFile(bytes, name, key, message, undefined, undefined, undefined, undefined,
 *   undefined, undefined, coreProgress(options.onProgress));
 * ```
 */
export function coreProgress(onProgress: unknown): CoreProgress | undefined {
  if (onProgress === undefined) return undefined;
  if (typeof onProgress !== 'function') {
    throw new MeshmarkError('INVALID_ARGUMENT', 'onProgress must be a function');
  }
  const report = onProgress as OnProgress;
  return (phase, done, total) => report({ phase, done, total });
}

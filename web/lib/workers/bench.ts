// Wall time of one embed and one informed extraction through a worker pool of each size asked,
// for `npm run bench`: what sharing the patch bases over workers buys on this machine.

import type { EmbedReport } from '../embed.js';
import { createMeshmarkWorker, type MeshmarkWorkerOptions } from './index.js';

/** One pool size's figures. */
export interface WorkerBenchRow {
  workers: number;
  /** Patches the mesh was split into (the jobs shared out). */
  patches: number;
  /** Seconds for `embedFile` on a started pool. */
  embedSeconds: number;
  /** Seconds for an informed `extractFile` of the marked copy against the original. */
  informedSeconds: number;
  /** Whether this size's marked file is byte-identical to the first size's. */
  identical: boolean;
}

/** What to measure. */
export interface WorkerBenchOptions extends Omit<MeshmarkWorkerOptions, 'workers'> {
  /** Pool sizes, in order; default `[1, 2, 4]`. */
  workers?: number[];
  key?: string;
  message?: string;
}

/**
 * Times embed and informed extract of `bytes` through pools of each size (workers started and
 * loaded before the clock starts, so start-up is not counted). Nothing is asserted.
 *
 * @example
 * ```ts
 * import { readFile } from 'node:fs/promises';
 * import { benchWorkers } from '../dist/lib/workers/bench.js'; // from scripts/, after npm run build
 *
 * for (const row of await benchWorkers(await readFile('bunny.obj'), 'bunny.obj')) console.log(row);
 * ```
 */
export async function benchWorkers(
  bytes: Uint8Array,
  name: string,
  options: WorkerBenchOptions = {},
): Promise<WorkerBenchRow[]> {
  const { workers = [1, 2, 4], key = 'bench key', message = 'bench', ...setup } = options;
  const rows: WorkerBenchRow[] = [];
  let first: Uint8Array | undefined;
  for (const size of workers) {
    const pool = createMeshmarkWorker({ ...setup, workers: size });
    try {
      await pool.ready();
      let started = performance.now();
      const marked = await pool.embedFile(bytes, name, { key, message, transfer: false });
      const embedSeconds = (performance.now() - started) / 1000;
      started = performance.now();
      await pool.extractFile(marked.bytes, name, {
        key,
        message,
        original: { bytes, name },
        transfer: false,
      });
      const informedSeconds = (performance.now() - started) / 1000;
      first ??= marked.bytes;
      const report: EmbedReport = marked.report;
      rows.push({
        workers: size,
        patches: report.patches,
        embedSeconds,
        informedSeconds,
        identical: sameBytes(first, marked.bytes),
      });
    } finally {
      pool.terminate();
    }
  }
  return rows;
}

function sameBytes(a: Uint8Array, b: Uint8Array): boolean {
  return a.length === b.length && a.every((v, i) => v === b[i]);
}

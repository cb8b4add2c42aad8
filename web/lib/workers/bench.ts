// Wall time of one embed and one informed extraction through a worker pool of each size asked,
// for `npm run bench`: what sharing the patch bases over workers buys on this machine.

import type { EmbedReport } from '../reports.js';
import { createMeshmarkWorker, type MeshmarkWorkerOptions } from './index.js';

/** One pool size's figures. */
export interface WorkerBenchRow {
  workers: number;
  /** Patches the mesh was split into (the jobs shared out). */
  patches: number;
  /** Seconds for `embedFile` on a started pool (the best of `repeat` runs). */
  embedSeconds: number;
  /** Seconds for an informed `extractFile` of the marked copy against the original (best). */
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
  /** Runs of each operation per pool size; the fastest counts (others' load only slows). */
  repeat?: number;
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
  const { workers = [1, 2, 4], key = 'bench key', message = 'bench', repeat = 3 } = options;
  const { wasm, workerUrl } = options;
  const rows: WorkerBenchRow[] = [];
  let first: Uint8Array | undefined;
  for (const size of workers) {
    const pool = createMeshmarkWorker({ wasm, workerUrl, workers: size });
    try {
      await pool.ready();
      let embedSeconds = Infinity;
      let informedSeconds = Infinity;
      let marked: { bytes: Uint8Array; report: EmbedReport } | undefined;
      for (let run = 0; run < repeat; run++) {
        let started = performance.now();
        marked = await pool.embedFile(bytes, name, { key, message, transfer: false });
        embedSeconds = Math.min(embedSeconds, (performance.now() - started) / 1000);
        started = performance.now();
        await pool.extractFile(marked.bytes, name, {
          key,
          message,
          original: { bytes, name },
          transfer: false,
        });
        informedSeconds = Math.min(informedSeconds, (performance.now() - started) / 1000);
      }
      if (marked === undefined) throw new RangeError('repeat must be at least 1');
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

// What tests/browser/workers.test.ts drives in Chromium: marks and reads a fixture through a
// worker pool (bundled by Vite from the built package) and on the page's own thread, and says
// whether the two agree, how often the page's timer ran meanwhile, and how an abort went.

import { embedFile, extractFile, MeshmarkError } from '../../../web/lib/index.js';
import { createMeshmarkWorker } from '../../../web/lib/workers/index.js';
import { served } from './served.js';

/** What one check found; the test asserts on it. */
export interface WorkerCheck {
  identical: boolean;
  reportsEqual: boolean;
  informedEqual: boolean;
  blindEqual: boolean;
  detected: boolean;
  /** Page timer ticks (every 10 ms) while the pool embedded: the page was never blocked. */
  ticks: number;
  phases: string[];
  abortedCode: string;
  afterAbortIdentical: boolean;
}

const KEY = 'worker key';
const MESSAGE = 'buyer42';

const same = (a: Uint8Array, b: Uint8Array): boolean =>
  a.length === b.length && a.every((v, i) => v === b[i]);

/** Compares the served fixture `name` marked and read through a pool with the page thread's. */
export async function meshmarkWorkerCheck(name: string, workers: number): Promise<WorkerCheck> {
  const options = { key: KEY, message: MESSAGE };
  const ref = await embedFile(await served(name), name, options);
  const original = { bytes: await served(name), name };
  const refInformed = await extractFile(ref.bytes, name, { ...options, original });
  const refBlind = await extractFile(ref.bytes, name, options);

  const pool = createMeshmarkWorker({ workers });
  try {
    let ticks = 0;
    const timer = setInterval(() => ticks++, 10);
    const phases = new Set<string>();
    const marked = await pool.embedFile(await served(name), name, {
      ...options,
      onProgress: ({ phase }) => phases.add(phase),
    });
    clearInterval(timer);
    const informed = await pool.extractFile(marked.bytes.slice(), name, {
      ...options,
      original: { bytes: await served(name), name },
    });
    const blind = await pool.extractFile(marked.bytes.slice(), name, options);

    const abort = new AbortController();
    const abortedCode = await pool
      .embedFile(await served(name), name, {
        ...options,
        signal: abort.signal,
        onProgress: ({ phase, done }) => {
          if (phase === 'spectra' && done >= 1) abort.abort();
        },
      })
      .then(
        () => 'not aborted',
        (e: unknown) => (e instanceof MeshmarkError ? e.code : String(e)),
      );
    const again = await pool.embedFile(await served(name), name, options);

    return {
      identical: same(marked.bytes, ref.bytes),
      reportsEqual: JSON.stringify(marked.report) === JSON.stringify(ref.report),
      informedEqual: JSON.stringify(informed) === JSON.stringify(refInformed),
      blindEqual: JSON.stringify(blind) === JSON.stringify(refBlind),
      detected: informed.detected && blind.detected,
      ticks,
      phases: [...phases],
      abortedCode,
      afterAbortIdentical: same(again.bytes, ref.bytes),
    };
  } finally {
    pool.terminate();
  }
}

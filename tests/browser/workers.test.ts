// The worker pool in real Chromium, bundled by Vite the way an app bundles the package (module
// Web Workers found through `new URL('./worker.js', import.meta.url)`): marked bytes and reports
// equal the page's own single-threaded run at 1 and 2 workers, the page's timer keeps ticking
// while the pool works, and an abort rejects with ABORTED with the pool working after it.

import { existsSync } from 'node:fs';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import type { PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { foreignRequests, type Browser } from '../helpers/browser.js';
import { fixture, root } from '../helpers/paths.js';
import { openPage, servePage } from '../helpers/test-page.js';
import type { WorkerCheck } from './lib-page/workers.js';

const pageDir = join(root, 'tests', 'browser', 'lib-page');
const FIXTURES = ['cow.obj'];

let server: PreviewServer;
let browser: Browser;
let page: Page;
let pageErrors: string[];

beforeAll(async () => {
  const builtWorker = join(root, 'dist', 'lib', 'workers', 'worker.js');
  if (!existsSync(builtWorker))
    throw new Error(`${builtWorker} is missing: run npm run build first`);
  const files = Object.fromEntries(FIXTURES.map((name) => [name, fixture(name)]));
  server = await servePage(pageDir, 'workers-page', files, 41760);
  ({ browser, page, pageErrors } = await openPage(server));
  await page.waitForFunction(() => 'meshmarkWorkerCheck' in globalThis);
});

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

describe('worker pool in Chromium', () => {
  it.each([1, 2])('cow.obj at %i workers matches the page thread, bit for bit', async (n) => {
    const result = await page.evaluate(
      ([name, workers]) =>
        (
          globalThis as unknown as {
            meshmarkWorkerCheck(name: string, workers: number): Promise<WorkerCheck>;
          }
        ).meshmarkWorkerCheck(name, workers),
      ['cow.obj', n] as const,
    );
    expect(result).toMatchObject({
      identical: true,
      reportsEqual: true,
      informedEqual: true,
      blindEqual: true,
      detected: true,
      phases: ['spectra', 'mark', 'write'],
      abortedCode: 'ABORTED',
      afterAbortIdentical: true,
    });
    // A blocked page thread would not tick at all during a second-long embed.
    expect(result.ticks).toBeGreaterThan(0);
    expect(pageErrors).toEqual([]);
    expect(foreignRequests(browser.requests)).toEqual([]);
  });
});

// The worker pool in real Chromium, bundled by Vite the way an app bundles the package (module
// Web Workers found through `new URL('./worker.js', import.meta.url)`): marked bytes and reports
// equal the page's own single-threaded run at 1 and 2 workers, the page's timer keeps ticking
// while the pool works, and an abort rejects with ABORTED with the pool working after it.

import { copyFileSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { build, preview, type PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { foreignRequests, launchChromium, type Browser } from '../helpers/browser.js';
import { fixture, outputDir, root } from '../helpers/paths.js';
import type { WorkerCheck } from './workers-page/main.js';

const pageDir = join(root, 'tests', 'browser', 'workers-page');
const FIXTURES = ['cow.obj'];

let server: PreviewServer;
let browser: Browser;
let page: Page;
const pageErrors: string[] = [];

beforeAll(async () => {
  const builtWorker = join(root, 'dist', 'lib', 'workers', 'worker.js');
  if (!existsSync(builtWorker))
    throw new Error(`${builtWorker} is missing: run npm run build first`);
  const outDir = join(outputDir(), 'workers-page');
  await build({
    configFile: false,
    root: pageDir,
    base: './',
    logLevel: 'warn',
    // The page is type-checked against the library's source but bundled from the built package
    // (dist/lib), which is what an app's bundler sees.
    resolve: { alias: [{ find: /^(.*)\/web\/lib\/(.*)$/, replacement: '$1/dist/lib/$2' }] },
    build: { outDir, emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 4000 },
    worker: { format: 'es' },
  });
  for (const name of FIXTURES) copyFileSync(fixture(name), join(outDir, name));
  server = await preview({
    configFile: false,
    root: pageDir,
    logLevel: 'warn',
    build: { outDir },
    preview: { host: '127.0.0.1', port: 41760, strictPort: false, open: false },
  });
  const url = server.resolvedUrls?.local[0];
  if (url === undefined) throw new Error('vite preview did not report its address');
  browser = await launchChromium();
  page = await browser.context.newPage();
  page.on('pageerror', (error) => pageErrors.push(error.message));
  await page.goto(url);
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

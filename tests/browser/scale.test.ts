// A million-vertex mesh (Spot with every triangle split into 361, made by scripts/subdivide.mjs
// and cached in the system's temp folder) marks and reads back against its original in real
// Chromium, on the page's own thread and through two Web Workers, with progress events; the
// seconds and Chromium's peak memory are printed, not asserted (`npm run bench` measures; this
// checks it works). With MESHMARK_SCALE=5m or 10m it runs a scan-sized mesh instead (the bunny
// split 144 or 289 ways, with noise), which is how `npm run bench` times those in Chromium.

import { join } from 'node:path';
import type { Page } from 'playwright-core';
import type { PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { scanMesh, subdividedMesh } from '../../scripts/subdivide.mjs';
import { foreignRequests, type Browser } from '../helpers/browser.js';
import { fixture, root } from '../helpers/paths.js';
import { sampleChromiumMemory } from '../helpers/memory.js';
import { openPage, servePage } from '../helpers/test-page.js';
import type { ScaleRun } from './lib-page/scale.js';

const pageDir = join(root, 'tests', 'browser', 'lib-page');
const SCANS: Record<string, number> = { '5m': 12, '10m': 17 };
const scan = SCANS[process.env.MESHMARK_SCALE ?? ''];
const MESH = scan === undefined ? 'spot-x361.ply' : `bunny-scan-x${scan * scan}.ply`;
const source = (): string =>
  scan === undefined
    ? subdividedMesh(fixture('spot.obj'), 19)
    : scanMesh(fixture('stanford-bunny.obj'), scan);

let server: PreviewServer;
let browser: Browser;
let page: Page;
let pageErrors: string[];

beforeAll(async () => {
  server = await servePage(pageDir, 'scale-page', { [MESH]: source() }, 41780);
  ({ browser, page, pageErrors } = await openPage(server));
  await page.waitForFunction(() => 'meshmarkScale' in globalThis);
}, 600_000);

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

describe(`${MESH} in Chromium`, () => {
  // The pool first: the page's own instance, once grown, keeps its memory, which would count
  // against the pool's run after it.
  it.each([2, 0])('marks and reads back at %i workers', { timeout: 900_000 }, async (workers) => {
    const memory = sampleChromiumMemory();
    const result = await page.evaluate(
      ([name, n]) =>
        (
          globalThis as unknown as {
            meshmarkScale(name: string, workers: number): Promise<ScaleRun>;
          }
        ).meshmarkScale(name, n),
      [MESH, workers] as const,
    );
    const peak = memory.stop();
    console.log(
      `${MESH} in Chromium at ${workers} workers: embed ${result.embedSeconds.toFixed(1)} s, ` +
        `informed extract ${result.informedSeconds.toFixed(1)} s, ` +
        `peak memory ${(peak / 2 ** 20).toFixed(0)} MiB (all Chromium processes, PSS)`,
    );
    expect(result).toMatchObject({ detected: true, bitErrors: 0 });
    expect(result.phases).toEqual(expect.arrayContaining(['spectra', 'mark', 'write']));
    expect(pageErrors).toEqual([]);
    expect(foreignRequests(browser.requests)).toEqual([]);
  });
});

// The built app on the formats of issue 23, in real Chromium: FBX, USDZ and COLLADA exports of
// the marked Duck verified against the GLB original, a 3MF verified alone, a 3MF marked and its
// download read back, an FBX dropped to be marked explained instead of written.

import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { preview, type PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { extractFile } from '../../web/lib/index.js';
import type { Browser } from '../helpers/browser.js';
import { fixture, outputDir, root } from '../helpers/paths.js';
import { openPage } from '../helpers/test-page.js';

const DIR = join(root, 'tests', 'fixtures', 'formats-ext');
const KEY = 'formats fixture key';

let server: PreviewServer;
let browser: Browser;
let page: Page;
let pageErrors: string[];

beforeAll(async () => {
  server = await preview({
    configFile: join(root, 'vite.config.ts'),
    logLevel: 'warn',
    preview: { host: '127.0.0.1', port: 41760, strictPort: false, open: false },
  });
  ({ browser, page, pageErrors } = await openPage(server));
});

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

async function verify(suspect: string, original?: string): Promise<string> {
  await page.setInputFiles('#verify-file', suspect);
  if (original !== undefined) await page.setInputFiles('#original-file', original);
  else await page.setInputFiles('#original-file', []);
  await page.fill('#verify-key', KEY);
  await page.click('#verify-button');
  await page.locator('#verdict:not([hidden]), #verify-error:not([hidden])').first().waitFor();
  if (await page.isVisible('#verify-error')) {
    throw new Error(`the page shows an error: ${await page.textContent('#verify-error')}`);
  }
  return (await page.textContent('#verdict')) ?? '';
}

describe('the app reads the new formats', () => {
  it.each(['duck.marked.blender.fbx', 'duck.marked.blender.usdz', 'duck.marked.assimp.dae'])(
    'verifies %s against the GLB original',
    async (file) => {
      const words = await verify(join(DIR, file), fixture('Duck.glb'));
      expect(words).toContain('duck23');
      const format = file.endsWith('.dae') ? 'COLLADA' : file.endsWith('.usdz') ? 'USDZ' : 'FBX';
      expect(await page.textContent('#verdict-figures')).toContain(`Suspect read as${format}`);
    },
  );

  it('verifies a marked 3MF alone', async () => {
    expect(await verify(join(DIR, 'duck.marked.lib3mf.3mf'))).toContain('duck23');
  });

  it('marks a 3MF and downloads a 3MF that carries the mark', async () => {
    await page.setInputFiles('#mark-file', join(DIR, 'spot.lib3mf-from-stl.3mf'));
    await expect
      .poll(() => page.textContent('#mark-view-note'))
      .toContain('spot.lib3mf-from-stl.3mf: drag');
    await page.fill('#mark-key', KEY);
    await page.fill('#mark-message', 'print23');
    const downloading = page.waitForEvent('download');
    await page.click('#mark-button');
    const download = await downloading;
    expect(download.suggestedFilename()).toBe('spot.lib3mf-from-stl.marked.3mf');
    const path = join(outputDir(), download.suggestedFilename());
    await download.saveAs(path);
    const report = await extractFile(new Uint8Array(readFileSync(path)), 'm.3mf', {
      key: KEY,
      message: 'print23',
    });
    expect(report).toMatchObject({ detected: true, bitErrors: 0 });
  });

  it('shows an FBX and says which format to mark instead', async () => {
    await page.setInputFiles('#mark-file', join(DIR, 'duck.blender.fbx'));
    await expect
      .poll(() => page.textContent('#mark-view-note'))
      .toContain('duck.blender.fbx: drag');
    await page.fill('#mark-key', KEY);
    await page.fill('#mark-message', 'x');
    await page.click('#mark-button');
    await page.locator('#mark-error').waitFor({ state: 'visible' });
    expect(await page.textContent('#mark-error')).toMatch(/FBX.*glTF\/GLB/s);
    expect(pageErrors).toEqual([]);
  });
});

// The built app in real Chromium: mark the sample and check the downloaded copy with the Node
// library, verify it in the page (blind, informed, wrong passphrase), show a readable error for a
// broken file, and make no request to any other origin. Screenshots go to test-output/.

import { existsSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { preview, type PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { extractFile } from '../../web/lib/index.js';
import { foreignRequests, launchChromium, type Browser } from '../helpers/browser.js';
import { appDir, fixture, outputDir, root } from '../helpers/paths.js';

const KEY = 'correct horse battery staple';
const MESSAGE = 'buyer42';

let server: PreviewServer;
let browser: Browser;
let page: Page;
let marked: string;
const pageErrors: string[] = [];

beforeAll(async () => {
  if (!existsSync(join(appDir, 'index.html')))
    throw new Error('dist/app is missing: run npm run build first');
  server = await preview({
    configFile: join(root, 'vite.config.ts'),
    logLevel: 'warn',
    preview: { host: '127.0.0.1', port: 41730, strictPort: false, open: false },
  });
  const url = server.resolvedUrls?.local[0];
  if (url === undefined) throw new Error('vite preview did not report its address');
  browser = await launchChromium();
  page = await browser.context.newPage();
  page.on('pageerror', (error) => pageErrors.push(error.message));
  await page.goto(url);
});

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

async function screenshot(name: string): Promise<void> {
  await page.screenshot({ path: join(outputDir(), `${name}.png`), fullPage: true });
}

async function verify(suspect: string, key: string, original?: string): Promise<string> {
  await page.setInputFiles('#verify-file', suspect);
  if (original !== undefined) await page.setInputFiles('#original-file', original);
  await page.fill('#verify-key', key);
  await page.click('#verify-button');
  await page.locator('#verdict:not([hidden]), #verify-error:not([hidden])').first().waitFor();
  if (await page.isVisible('#verify-error')) {
    throw new Error(`the page shows an error: ${await page.textContent('#verify-error')}`);
  }
  return (await page.textContent('#verdict')) ?? '';
}

describe('the app', () => {
  it('opens with the sample model ready to mark', async () => {
    await expect.poll(() => page.textContent('#mark-file-name')).toContain('spot.obj');
    expect(await page.isEnabled('#mark-button')).toBe(true);
    await screenshot('1-opened');
  });

  it('marks the sample and downloads spot.marked.obj, which the Node library reads back', async () => {
    await page.fill('#mark-message', MESSAGE);
    await page.fill('#mark-key', KEY);
    const downloading = page.waitForEvent('download');
    await page.click('#mark-button');
    const failed = page
      .locator('#mark-error')
      .waitFor({ state: 'visible' })
      .then(async () => {
        throw new Error(`the page shows an error: ${await page.textContent('#mark-error')}`);
      });
    const download = await Promise.race([downloading, failed]);
    failed.catch(() => undefined); // it may still settle after the download won the race
    expect(download.suggestedFilename()).toBe('spot.marked.obj');
    marked = join(outputDir(), 'spot.marked.obj');
    await download.saveAs(marked);

    expect(await page.textContent('#r-capacity')).toMatch(/\d+ carriers in \d+ patches/);
    expect(await page.textContent('#r-mrms')).toMatch(/%/);
    expect(await page.textContent('#r-hausdorff')).toMatch(/%/);
    expect(await page.textContent('#r-time')).toMatch(/\d s$/);
    await screenshot('2-marked');

    const report = await extractFile(new Uint8Array(readFileSync(marked)), 'spot.marked.obj', {
      key: KEY,
      message: MESSAGE,
    });
    expect(report).toMatchObject({ detected: true, message: MESSAGE, bitErrors: 0 });
  });

  it('verifies the marked copy, blind and against the original', async () => {
    expect(await verify(marked, KEY)).toContain(
      `Marked: this model carries the message “${MESSAGE}”`,
    );
    await screenshot('3-verified');
    const informed = await verify(marked, KEY, fixture('spot.obj'));
    expect(informed).toContain(MESSAGE);
    expect(informed).toContain('compared against the original');
  });

  it('finds no mark under a wrong passphrase, with or without the original', async () => {
    const informed = await verify(marked, 'not the passphrase');
    expect(informed).toContain('No mark made with this passphrase was found');
    expect(informed).toContain('compared against the original');
    await page.click('#original-clear');
    const blind = await verify(marked, 'not the passphrase');
    expect(blind).toContain('No mark made with this passphrase was found');
    expect(blind).not.toContain('compared against the original');
    await screenshot('4-wrong-key');
  });

  it('explains a broken file in words, naming it', async () => {
    await page.setInputFiles('#mark-file', {
      name: 'broken.obj',
      mimeType: 'text/plain',
      buffer: Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n'),
    });
    await page.click('#mark-button');
    const error = page.locator('#mark-error');
    await error.waitFor({ state: 'visible' });
    expect(await error.textContent()).toMatch(/^broken\.obj: face 1 refers to vertex 99/);
    await screenshot('5-broken-file');
  });

  it('made no request to any other origin, and threw no page error', () => {
    expect(browser.requests.length).toBeGreaterThan(0);
    expect(foreignRequests(browser.requests)).toEqual([]);
    expect(pageErrors).toEqual([]);
  });
});

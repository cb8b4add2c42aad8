// Pages for the browser tests: a page folder bundled by Vite from the built package (dist/lib,
// which is what an app's bundler sees), with files copied beside it and served by vite preview;
// and any served site opened in a fresh Chromium that records the page's errors.

import { copyFileSync } from 'node:fs';
import { join } from 'node:path';
import type { Page } from 'playwright-core';
import { build, preview, type PreviewServer } from 'vite';
import { launchChromium, type Browser } from './browser.js';
import { outputDir } from './paths.js';

/**
 * Builds `pageDir` into test-output/`name` (its own folder for each test, which may run beside
 * another serving the same page), copies `files` (served name → source path) beside it and
 * serves it on `port` or the next free one.
 */
export async function servePage(
  pageDir: string,
  name: string,
  files: Record<string, string>,
  port: number,
): Promise<PreviewServer> {
  const outDir = join(outputDir(), name);
  await build({
    configFile: false,
    root: pageDir,
    base: './',
    logLevel: 'warn',
    // The page is type-checked against the library's source but bundled from the built package.
    resolve: { alias: [{ find: /^(.*)\/web\/lib\/(.*)$/, replacement: '$1/dist/lib/$2' }] },
    build: { outDir, emptyOutDir: true, target: 'es2022', chunkSizeWarningLimit: 4000 },
    worker: { format: 'es' },
  });
  for (const [name, source] of Object.entries(files)) copyFileSync(source, join(outDir, name));
  return preview({
    configFile: false,
    root: pageDir,
    logLevel: 'warn',
    build: { outDir },
    preview: { host: '127.0.0.1', port, strictPort: false, open: false },
  });
}

/** A served site open in Chromium, and the errors its page has thrown so far. */
export interface OpenPage {
  browser: Browser;
  page: Page;
  pageErrors: string[];
}

/** Opens what `server` serves in a fresh Chromium. */
export async function openPage(server: PreviewServer): Promise<OpenPage> {
  const url = server.resolvedUrls?.local[0];
  if (url === undefined) throw new Error('vite preview did not report its address');
  const browser = await launchChromium();
  const page = await browser.context.newPage();
  const pageErrors: string[] = [];
  page.on('pageerror', (error) => pageErrors.push(error.message));
  await page.goto(url);
  return { browser, page, pageErrors };
}

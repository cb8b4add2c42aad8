// The built app in real Chromium: open with the sample, mark it and check the download with the
// Node library; compare (side by side, swipe, heat-map) and a short robustness run render; verify
// a marked and an unmarked suspect and download the report; trace a buyer's copy from a dropped
// recipients list; drop a fixture mesh and mark it; bad files are explained; the app reloads
// offline; no request goes to any other origin.
// Screenshots of each main view go to test-output/.

import { createHash } from 'node:crypto';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import { basename, join } from 'node:path';
import type { Download, Page } from 'playwright-core';
import { preview, type PreviewServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import {
  attackFile,
  extractFile,
  prepareFile,
  type ExtractReport,
  type MeshFile,
} from '../../web/lib/index.js';
import { foreignRequests, type Browser } from '../helpers/browser.js';
import { readObj, toOff, toPly, toStl } from '../helpers/convert.js';
import { glbToGltf } from '../helpers/gltf.js';
import { appDir, fixture, outputDir, root } from '../helpers/paths.js';
import { openPage } from '../helpers/test-page.js';

const KEY = 'correct horse battery staple';
const MESSAGE = 'buyer42';

let server: PreviewServer;
let browser: Browser;
let page: Page;
let marked: string;
let pageErrors: string[];

beforeAll(async () => {
  if (!existsSync(join(appDir, 'index.html')))
    throw new Error('dist/app is missing: run npm run build first');
  server = await preview({
    configFile: join(root, 'vite.config.ts'),
    logLevel: 'warn',
    preview: { host: '127.0.0.1', port: 41730, strictPort: false, open: false },
  });
  ({ browser, page, pageErrors } = await openPage(server));
});

afterAll(async () => {
  await browser?.close();
  await server?.close();
});

async function screenshot(name: string, selector?: string): Promise<void> {
  const path = join(outputDir(), `${name}.png`);
  if (selector === undefined) await page.screenshot({ path, fullPage: true });
  else await page.locator(selector).screenshot({ path });
}

/** Share of the canvas's pixels that are painted, and share that are clearly coloured (not grey). */
function canvasInk(id: string): Promise<{ painted: number; coloured: number }> {
  return page.evaluate((canvasId) => {
    const canvas = document.getElementById(canvasId) as HTMLCanvasElement;
    const copy = document.createElement('canvas');
    copy.width = canvas.width;
    copy.height = canvas.height;
    const g = copy.getContext('2d')!;
    g.drawImage(canvas, 0, 0);
    const data = g.getImageData(0, 0, copy.width, copy.height).data;
    let painted = 0;
    let coloured = 0;
    for (let i = 0; i < data.length; i += 4) {
      if (data[i + 3]! === 0) continue;
      painted++;
      const [r, gr, b] = [data[i]!, data[i + 1]!, data[i + 2]!];
      if (Math.max(r, gr, b) - Math.min(r, gr, b) > 60) coloured++;
    }
    const total = data.length / 4 || 1;
    return { painted: painted / total, coloured: coloured / total };
  }, id);
}

/** Drops files on a drop zone the way a browser does: a drop event carrying a DataTransfer. */
async function drop(selector: string, paths: string[]): Promise<void> {
  const files = paths.map((path) => ({
    name: basename(path),
    data: readFileSync(path).toString('base64'),
  }));
  const transfer = await page.evaluateHandle((items) => {
    const dt = new DataTransfer();
    for (const item of items) {
      const bytes = Uint8Array.from(atob(item.data), (c) => c.charCodeAt(0));
      dt.items.add(new File([bytes], item.name));
    }
    return dt;
  }, files);
  await page.dispatchEvent(selector, 'drop', { dataTransfer: transfer });
}

/** Clicks `selector` and waits for the download it starts. */
async function downloadOn(selector: string): Promise<Download> {
  const downloading = page.waitForEvent('download');
  await page.click(selector);
  return downloading;
}

/** Saves `download` into test-output under its own name; returns the path. */
async function save(download: Download): Promise<string> {
  const path = join(outputDir(), download.suggestedFilename());
  await download.saveAs(path);
  return path;
}

/** Reads the mark in a saved file with the Node library, as a user's own check would. */
function readMark(path: string, siblings?: MeshFile[]): Promise<ExtractReport> {
  return extractFile(new Uint8Array(readFileSync(path)), basename(path), {
    key: KEY,
    message: MESSAGE,
    ...(siblings !== undefined ? { siblings } : {}),
  });
}

/** A file for page.setInputFiles. */
function asFile(
  name: string,
  bytes: Uint8Array,
): { name: string; mimeType: string; buffer: Buffer } {
  return { name, mimeType: 'application/octet-stream', buffer: Buffer.from(bytes) };
}

/** Presses Mark and waits for the download, failing with the page's error if it shows one. */
async function markAndDownload(): Promise<Download> {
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
  return download;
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
  it('opens with the sample model ready to mark, shown in the viewer', async () => {
    await expect.poll(() => page.textContent('#mark-file-name')).toContain('spot.obj');
    expect(await page.isEnabled('#mark-button')).toBe(true);
    await expect.poll(async () => (await canvasInk('mark-canvas')).painted).toBeGreaterThan(0.03);
    expect(await page.textContent('#strength-words')).toMatch(/0\.0085 % of the bounding-box/);
    await screenshot('1-opened');
  });

  it('marks the sample and downloads spot.marked.obj, which the Node library reads back', async () => {
    await page.fill('#mark-message', MESSAGE);
    await page.fill('#mark-key', KEY);
    const download = await markAndDownload();
    expect(download.suggestedFilename()).toBe('spot.marked.obj');
    marked = await save(download);

    expect(await page.textContent('#r-capacity')).toMatch(/\d+ carriers in \d+ patches/);
    expect(await page.textContent('#r-mrms')).toMatch(/%/);
    expect(await page.textContent('#r-hausdorff')).toMatch(/%/);
    expect(await page.textContent('#r-time')).toMatch(/\d s$/);
    await screenshot('2-marked', '#mark');

    expect(await readMark(marked)).toMatchObject({
      detected: true,
      message: MESSAGE,
      bitErrors: 0,
    });
  });

  it('compares original and marked side by side, by swipe and as a heat-map', async () => {
    await page.locator('#compare-body').waitFor({ state: 'visible' });
    await expect
      .poll(async () => (await canvasInk('compare-canvas')).painted)
      .toBeGreaterThan(0.03);
    expect(await page.textContent('#compare-note')).toMatch(/Largest vertex displacement/);
    await screenshot('3-compare-side', '#compare');
    await page.check('input[name="compare-mode"][value="swipe"]');
    await page.locator('#compare-swipe').fill('30');
    // The line itself can be dragged.
    const line = (await page.locator('#compare-line').boundingBox())!;
    const canvas = (await page.locator('#compare-canvas').boundingBox())!;
    await page.mouse.move(line.x + line.width / 2, line.y + line.height / 2);
    await page.mouse.down();
    await page.mouse.move(canvas.x + canvas.width * 0.6, line.y + line.height / 2, { steps: 4 });
    await page.mouse.up();
    expect(Number(await page.inputValue('#compare-swipe'))).toBeCloseTo(60, -1);
    await expect
      .poll(async () => (await canvasInk('compare-canvas')).painted)
      .toBeGreaterThan(0.03);
    await screenshot('4-compare-swipe', '#compare');
    await page.check('input[name="compare-mode"][value="heat"]');
    await page.locator('#heat-legend').waitFor({ state: 'visible' });
    expect(await page.textContent('#heat-legend')).toMatch(/% of the bounding-box diagonal/);
    // The heat-map paints the mesh in the colour scale, not in the plain grey.
    await expect
      .poll(async () => (await canvasInk('compare-canvas')).coloured)
      .toBeGreaterThan(0.02);
    await screenshot('5-compare-heatmap', '#compare');
  });

  it('runs a short robustness report and plots bit errors against strength', async () => {
    await page.locator('#robust-form').waitFor({ state: 'visible' });
    await page.locator('#robust-attacks input[value="noise"]').waitFor();
    for (const box of await page.locator('#robust-attacks input').all()) {
      if ((await box.getAttribute('value')) !== 'noise') await box.uncheck();
    }
    await page.selectOption('#robust-levels', 'quick');
    expect(await page.textContent('#robust-plan')).toMatch(/^2 steps/);
    await page.click('#robust-run');
    await expect
      .poll(() => page.textContent('#robust-status'), { timeout: 60_000 })
      .toMatch(/^Done: 2 attacks/);
    expect(await page.isVisible('#robust-error')).toBe(false);
    expect(await page.textContent('#robust-plots figcaption')).toMatch(/with the original: found/);
    const plot = page.locator('#robust-plots figure svg');
    expect(await plot.count()).toBe(1);
    expect(await plot.locator('circle').count()).toBe(2);
    expect(await plot.getAttribute('aria-label')).toMatch(/bit errors 0 at 0\.05/);
    const download = await downloadOn('#robust-download');
    const results = JSON.parse(readFileSync(await download.path(), 'utf8'));
    expect(results).toMatchObject({ model: 'spot.marked.obj', complete: true });
    expect(results.steps.map((s: { level: number }) => s.level)).toEqual([0.05, 0.3]);
    expect(results.steps[0].informed).toMatchObject({ detected: true, bitErrors: 0 });
    await screenshot('6-robustness', '#robustness');
  });

  it('cancels a robustness run, and runs again (also blind) in a fresh worker', async () => {
    for (const box of await page.locator('#robust-attacks input').all()) await box.check();
    await page.selectOption('#robust-levels', 'all');
    await page.click('#robust-run');
    await expect.poll(() => page.textContent('#robust-status')).toMatch(/^Step 1 of \d+/);
    await page.click('#robust-cancel');
    await expect.poll(() => page.textContent('#robust-status')).toBe('Cancelled.');
    expect(await page.isVisible('#robust-progress')).toBe(false);
    for (const box of await page.locator('#robust-attacks input').all()) {
      if ((await box.getAttribute('value')) !== 'smooth') await box.uncheck();
    }
    await page.selectOption('#robust-levels', 'one');
    await page.check('#robust-blind');
    await page.click('#robust-run');
    await expect
      .poll(() => page.textContent('#robust-status'), { timeout: 60_000 })
      .toBe('Done: 1 attack run and read back.');
    // One level, read two ways: with the original and blind.
    expect(await page.locator('#robust-plots svg circle').count()).toBe(2);
    expect(await page.locator('#robust-plots svg circle.blind').count()).toBe(1);
    await page.uncheck('#robust-blind');
  });

  it('verifies the marked copy, blind and against the original, and writes a report', async () => {
    expect(await verify(marked, KEY)).toContain(
      `Marked: this model carries the message “${MESSAGE}”`,
    );
    expect(await page.textContent('#verdict-figures')).toContain(
      'Chance that an unmarked model scores this well',
    );
    const informed = await verify(marked, KEY, fixture('spot.obj'));
    expect(informed).toContain(MESSAGE);
    expect(informed).toContain('compared against the original');
    await expect.poll(async () => (await canvasInk('verify-canvas')).painted).toBeGreaterThan(0.03);
    expect(await page.textContent('#verify-view-note')).toMatch(/over the original/);
    await screenshot('7-verified', '#verify');

    const download = await downloadOn('#verify-report-button');
    expect(download.suggestedFilename()).toBe('spot.marked.verification.json');
    const report = JSON.parse(readFileSync(await save(download), 'utf8'));
    const sha = (file: string) => createHash('sha256').update(readFileSync(file)).digest('hex');
    expect(report.files.suspect).toMatchObject({ name: 'spot.marked.obj', sha256: sha(marked) });
    expect(report.files.original).toMatchObject({
      name: 'spot.obj',
      sha256: sha(fixture('spot.obj')),
    });
    expect(report.result).toMatchObject({ detected: true, message: MESSAGE, evidence: 'informed' });
    expect(report.verdict.found).toBe(true);
    expect(Date.parse(report.createdAt)).toBeGreaterThan(0);
    expect(JSON.stringify(report)).not.toContain(KEY);

    const html = await downloadOn('#verify-report-html');
    expect(html.suggestedFilename()).toBe('spot.marked.verification.html');
    const text = readFileSync(await save(html), 'utf8');
    expect(text).toContain(sha(marked));
    expect(text).toContain('Marked: this model carries');
    expect(text).not.toMatch(/<script|src=|href=/);
  });

  it('finds the mark in a re-posed copy and lays it over the original', async () => {
    const posed = await attackFile(new Uint8Array(readFileSync(marked)), 'spot.marked.obj', {
      attack: 'similarity',
      level: 0,
      seed: 3,
    });
    const path = join(outputDir(), 'spot.posed.obj');
    writeFileSync(path, posed.bytes);
    expect(await verify(path, KEY, fixture('spot.obj'))).toContain(MESSAGE);
    // The transform the core's registration found brings the moved copy back onto the original.
    await expect
      .poll(() => page.textContent('#verify-view-note'))
      .toMatch(/registered by the check/);
    const note = (await page.textContent('#verify-view-note')) ?? '';
    expect(Number(/residual ([\d.e+-]+) %/.exec(note)?.[1])).toBeLessThan(1);
    await screenshot('8-posed-overlay', '#verify');
    await page.uncheck('#verify-align');
    expect(await page.textContent('#verify-view-note')).toMatch(/as they are in their files/);
    await page.check('#verify-align');
  });

  it('finds the mark in a scene beside another model and lights where it is', async () => {
    // The marked Spot as one object of an OBJ scene, a cow twice its size beside it as another.
    const spot = readFileSync(marked, 'utf8');
    const count = spot.split('\n').filter((l) => l.startsWith('v ')).length;
    const cow = readFileSync(fixture('cow.obj'), 'utf8')
      .split('\n')
      .map((l) => {
        const [tag, ...rest] = l.trim().split(/\s+/);
        if (tag === 'v')
          return `v ${0.2 * Number(rest[0]) + 2} ${0.2 * Number(rest[1])} ${0.2 * Number(rest[2])}`;
        if (tag === 'f') return `f ${rest.map((i) => Number(i) + count).join(' ')}`;
        return '';
      });
    const path = join(outputDir(), 'scene.obj');
    writeFileSync(path, `o spot\n${spot}\no cow\n${cow.join('\n')}\n`);
    const words = await verify(path, KEY, fixture('spot.obj'));
    expect(words).toContain(MESSAGE);
    expect(words).toContain('read in the file’s part “spot”');
    await expect.poll(() => page.textContent('#verify-view-note')).toMatch(/lit orange/);
    const note = (await page.textContent('#verify-view-note')) ?? '';
    const share = Number(/lit orange \((\d+) % of the file’s vertices\)/.exec(note)?.[1]);
    expect(share).toBeGreaterThan(30);
    expect(share).toBeLessThan(95);
    await screenshot('8b-scene-highlight', '#verify');
  });

  it('finds no mark under a wrong passphrase, with or without the original', async () => {
    const informed = await verify(marked, 'not the passphrase');
    expect(informed).toContain('No mark made with this passphrase was found');
    expect(informed).toContain('compared against the original');
    await page.click('#original-clear');
    const blind = await verify(marked, 'not the passphrase');
    expect(blind).toContain('No mark made with this passphrase was found');
    expect(blind).not.toContain('compared against the original');
  });

  it('finds no mark in an unmarked suspect', async () => {
    await page.fill('#verify-message', MESSAGE);
    const words = await verify(fixture('cow.obj'), KEY);
    expect(words).toContain('No mark made with this passphrase was found');
    expect(await page.textContent('#verdict-figures')).toMatch(/\d+ of 64 bits differ/);
    await screenshot('9-unmarked', '#verify');
  });

  it('names the buyer who leaked a copy from a dropped recipients list, and reports every one', async () => {
    // Ten buyers' copies of cow.obj, marked by the Node library with their derived payloads.
    const ids = Array.from({ length: 10 }, (_, i) => `buyer${i}`);
    const cow = new Uint8Array(readFileSync(fixture('cow.obj')));
    const prepared = await prepareFile(cow, 'cow.obj');
    const leak = join(outputDir(), 'cow.buyer4.obj');
    try {
      writeFileSync(leak, prepared.embedFile({ key: KEY, recipient: 'buyer4' }).bytes);
    } finally {
      prepared.dispose();
    }
    const csv = join(outputDir(), 'buyers.csv');
    writeFileSync(csv, `id\n${ids.join('\n')}\n`);
    const expected = await page.inputValue('#verify-message');
    await page.fill('#verify-message', '');
    await drop('#recipients-drop', [csv]);
    await expect.poll(() => page.textContent('#recipients-file-name')).toBe('buyers.csv');
    const words = await verify(leak, KEY, fixture('cow.obj'));
    expect(words).toContain('This copy was leaked by buyer4.');
    expect(await page.textContent('#verdict-figures')).toContain('buyer4 (of 10 on the list)');
    await screenshot('9b-traced', '#verify');

    const report = JSON.parse(
      readFileSync(await save(await downloadOn('#verify-report-button')), 'utf8'),
    );
    expect(report.files.recipients).toMatchObject({ name: 'buyers.csv' });
    expect(report.result.trace).toMatchObject({ named: ['buyer4'], recipients: 10 });
    expect(report.result.trace.results).toHaveLength(10);
    const html = readFileSync(await save(await downloadOn('#verify-report-html')), 'utf8');
    for (const id of ids) expect(html).toContain(`<td>${id}</td>`);

    // Another buyer's list does not name anyone; without the list, the plain verdict is back.
    writeFileSync(csv, 'id\nsomeone\nelse\n');
    await page.setInputFiles('#recipients-file', csv);
    expect(await verify(leak, KEY, fixture('cow.obj'))).toContain(
      'No buyer on the list can be named',
    );
    await page.click('#recipients-clear');
    expect(await page.textContent('#recipients-file-name')).toBe('No recipients list');
    expect(await verify(leak, KEY, fixture('cow.obj'))).toContain('Marked: this model carries');
    await page.click('#original-clear');
    await page.fill('#verify-message', expected);
  });

  it('marks a dropped fixture mesh and downloads it with its own name', async () => {
    await drop('#mark-drop', [fixture('cow.obj')]);
    await expect.poll(() => page.textContent('#mark-file-name')).toContain('cow.obj');
    await expect.poll(() => page.textContent('#mark-view-note')).toMatch(/^cow\.obj: drag/);
    const download = await markAndDownload();
    expect(download.suggestedFilename()).toBe('cow.marked.obj');
    expect(await readMark(await save(download))).toMatchObject({
      detected: true,
      message: MESSAGE,
      bitErrors: 0,
    });

    // "Verify this copy" puts the marked copy and its original into Verify.
    await page.click('#mark-to-verify');
    expect(await page.textContent('#verify-file-name')).toBe('cow.marked.obj');
    expect(await page.textContent('#original-file-name')).toBe('cow.obj');
    await page.fill('#verify-key', KEY);
    await page.click('#verify-button');
    await page.locator('#verdict:not([hidden])').waitFor();
    expect(await page.textContent('#verdict')).toContain('compared against the original');
    expect(await page.textContent('#verdict-figures')).toContain('0 of 64 bits differ');
  });

  it('shows PLY, STL, OFF, OBJ with its MTL, and GLB with its textures', async () => {
    const cow = readObj(fixture('cow.obj'));
    const cube =
      'mtllib cube.mtl\nusemtl red\n' +
      'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n' +
      'f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n' +
      'f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n';
    const cases = [
      { files: [{ name: 'cow.ply', bytes: toPly(cow) }], coloured: false },
      { files: [{ name: 'cow.stl', bytes: toStl(cow) }], coloured: false },
      { files: [{ name: 'cow.off', bytes: toOff(cow) }], coloured: false },
      {
        files: [
          { name: 'cube.obj', bytes: new TextEncoder().encode(cube) },
          { name: 'cube.mtl', bytes: new TextEncoder().encode('newmtl red\nKd 0.9 0.1 0.1\n') },
        ],
        coloured: true,
      },
      { files: [{ name: 'Duck.glb', bytes: readFileSync(fixture('Duck.glb')) }], coloured: true },
    ];
    for (const { files, coloured } of cases) {
      const main = files[0]!.name;
      await page.setInputFiles(
        '#mark-file',
        files.map(({ name, bytes }) => asFile(name, bytes)),
      );
      await expect.poll(() => page.textContent('#mark-view-note')).toContain(`${main}: drag`);
      // The frame is drawn on the next animation frame after the note changes.
      await expect
        .poll(async () => (await canvasInk('mark-canvas')).painted, { message: main })
        .toBeGreaterThan(0.01);
      if (coloured) {
        await expect
          .poll(async () => (await canvasInk('mark-canvas')).coloured, { message: main })
          .toBeGreaterThan(0.01);
      }
    }
    await screenshot('10-glb', '#mark');

    // A .gltf with an external .bin: alone it cannot be shown, and the page says what is missing.
    const { gltf, bin } = glbToGltf(readFileSync(fixture('BoxTextured.glb')), 'box.bin');
    await page.setInputFiles('#mark-file', [asFile('box.gltf', gltf)]);
    await expect
      .poll(() => page.textContent('#mark-view-note'))
      .toBe('Cannot show box.gltf: it needs box.bin: drop it together with box.gltf');
    await page.setInputFiles('#mark-file', [asFile('box.gltf', gltf), asFile('box.bin', bin)]);
    await expect.poll(() => page.textContent('#mark-view-note')).toContain('box.gltf: drag');
    await expect.poll(async () => (await canvasInk('mark-canvas')).painted).toBeGreaterThan(0.01);
    expect(await page.textContent('#mark-file-name')).toContain('box.gltf + 1 more');

    // A PLY is marked and downloaded as PLY.
    await page.setInputFiles('#mark-file', asFile('cow.ply', toPly(cow)));
    const download = await markAndDownload();
    expect(download.suggestedFilename()).toBe('cow.marked.ply');
    expect(await readMark(await save(download))).toMatchObject({ detected: true, bitErrors: 0 });
  });

  it('marks a GLB and a .gltf with its .bin, downloading every file written', async () => {
    await page.setInputFiles('#mark-file', fixture('Duck.glb'));
    await expect.poll(() => page.textContent('#mark-view-note')).toContain('Duck.glb: drag');
    const glb = await markAndDownload();
    expect(glb.suggestedFilename()).toBe('Duck.marked.glb');
    expect(await readMark(await save(glb))).toMatchObject({ detected: true, bitErrors: 0 });
    await page.locator('#compare-body').waitFor({ state: 'visible' });
    await expect.poll(() => page.textContent('#compare-note')).toMatch(/Largest vertex/);
    // The robustness report attacks a GLB too (simplification writes a new GLB).
    await page.locator('#robust-attacks input[value="simplify"]').waitFor();
    for (const box of await page.locator('#robust-attacks input').all()) {
      if ((await box.getAttribute('value')) === 'simplify') await box.check();
      else await box.uncheck();
    }
    await page.selectOption('#robust-levels', 'one');
    await page.click('#robust-run');
    await expect
      .poll(() => page.textContent('#robust-status'), { timeout: 60_000 })
      .toBe('Done: 1 attack run and read back.');
    expect(await page.isVisible('#robust-error')).toBe(false);
    expect(await page.locator('#robust-plots svg circle').count()).toBe(1);

    const { gltf, bin } = glbToGltf(readFileSync(fixture('Duck.glb')), 'duck.bin');
    await page.setInputFiles('#mark-file', [asFile('duck.gltf', gltf), asFile('duck.bin', bin)]);
    await expect.poll(() => page.textContent('#mark-view-note')).toContain('duck.gltf: drag');
    const downloads: Download[] = [];
    page.on('download', (d) => downloads.push(d));
    await markAndDownload();
    await expect
      .poll(() => downloads.map((d) => d.suggestedFilename()).sort())
      .toEqual(['duck.marked.bin', 'duck.marked.gltf']);
    const paths = new Map<string, string>();
    for (const d of downloads) paths.set(d.suggestedFilename(), await save(d));
    const markedBin = new Uint8Array(readFileSync(paths.get('duck.marked.bin')!));
    const siblings = [{ name: 'duck.marked.bin', bytes: markedBin }];
    expect(await readMark(paths.get('duck.marked.gltf')!, siblings)).toMatchObject({
      detected: true,
      bitErrors: 0,
    });
    await screenshot('11-gltf-marked', '#mark');
  });

  it('explains a broken file and a file that is no model, in words', async () => {
    await page.setInputFiles('#mark-file', {
      name: 'broken.obj',
      mimeType: 'text/plain',
      buffer: Buffer.from('v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n'),
    });
    await page.click('#mark-button');
    const error = page.locator('#mark-error');
    await error.waitFor({ state: 'visible' });
    expect(await error.textContent()).toMatch(/^broken\.obj: face 1 refers to vertex 99/);
    await screenshot('12-broken-file', '#mark');
    await page.setInputFiles('#mark-file', {
      name: 'notes.txt',
      mimeType: 'text/plain',
      buffer: Buffer.from('hello'),
    });
    await expect.poll(() => error.textContent()).toMatch(/^notes\.txt: not a model file/);
  });

  it('reloads offline from its service worker cache', async () => {
    await page.evaluate(() => navigator.serviceWorker.ready.then(() => undefined));
    await browser.context.setOffline(true);
    try {
      await page.reload();
      await expect.poll(() => page.textContent('#mark-file-name')).toContain('spot.obj');
      expect(await page.isEnabled('#mark-button')).toBe(true);
    } finally {
      await browser.context.setOffline(false);
    }
  });

  it('fits a narrow screen', async () => {
    await page.setViewportSize({ width: 420, height: 900 });
    const overflow = await page.evaluate(
      () => document.documentElement.scrollWidth - document.documentElement.clientWidth,
    );
    expect(overflow).toBeLessThanOrEqual(0);
    await screenshot('13-narrow');
    await page.setViewportSize({ width: 1200, height: 900 });
  });

  it('made no request to any other origin, and threw no page error', () => {
    expect(browser.requests.length).toBeGreaterThan(0);
    expect(foreignRequests(browser.requests)).toEqual([]);
    expect(pageErrors).toEqual([]);
  });
});

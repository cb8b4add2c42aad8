// The web's everyday glTF tools as clients of a marked file: gltf-transform's `optimize` with its
// defaults (it welds, simplifies within its error bound and quantizes), its `simplify`, and
// gltfpack with its defaults, each run for real on a marked asset, whose copy must then read
// back blind, the mark found with 0 bit errors (the radial layer); and gltfpack's simplifier,
// after which the reader searches for the radial layer's frame. GlassVaseFlowers shows one
// mesh twice, and `optimize` joins the two instances into one primitive: read blind, it needs
// the reader's copies side by side.

import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { embedFile, extractFile } from '../../dist/lib/index.js';
import { root } from '../helpers/paths.js';

const key = 'tool chain passphrase';
const message = 'tools-21';
const bin = (name: string) => join(root, 'node_modules', '.bin', name);
const work = mkdtempSync(join(tmpdir(), 'meshmark-tools-'));
afterAll(() => rmSync(work, { recursive: true, force: true }));

const tools: [string, (input: string, output: string) => [string, string[]]][] = [
  ['gltf-transform optimize', (i, o) => [bin('gltf-transform'), ['optimize', i, o]]],
  ['gltf-transform simplify', (i, o) => [bin('gltf-transform'), ['simplify', i, o]]],
  ['gltfpack', (i, o) => [bin('gltfpack'), ['-i', i, '-o', o]]],
];

const assets: [string, string][] = [
  ['DamagedHelmet', join(root, 'tests', 'fixtures', 'assets', 'DamagedHelmet.glb')],
  ['Duck', join(root, 'tests', 'fixtures', 'meshes', 'Duck.glb')],
  ['GlassVaseFlowers', join(root, 'tests', 'fixtures', 'assets', 'GlassVaseFlowers.glb')],
];

/** The asset marked once, written to the work folder; its path. */
const markedFiles = new Map<string, Promise<string>>();
const markedFile = (asset: string, source: string): Promise<string> => {
  let file = markedFiles.get(asset);
  if (!file) {
    file = (async () => {
      const out = await embedFile(new Uint8Array(readFileSync(source)), `${asset}.glb`, {
        key,
        message,
      });
      const path = join(work, `${asset}.marked.glb`);
      writeFileSync(path, out.bytes);
      return path;
    })();
    markedFiles.set(asset, file);
  }
  return file;
};

/** Runs `tool` on the marked asset and reads the output back blind. */
async function throughTool(
  [asset, source]: [string, string],
  tool: string,
  command: (i: string, o: string) => [string, string[]],
) {
  const input = await markedFile(asset, source);
  const output = join(work, `${asset}.${tool.replace(/\W+/g, '-')}.glb`);
  const [exe, args] = command(input, output);
  const run = spawnSync(exe, args, { encoding: 'utf8' });
  expect(run.status, run.stderr).toBe(0);
  // The tool changed the connectivity: the copy is not the marked file read again.
  expect(readFileSync(output).equals(readFileSync(input))).toBe(false);
  return extractFile(new Uint8Array(readFileSync(output)), 'copy.glb', { key, message });
}

describe.each(assets)('%s', (asset, source) => {
  it.each(tools)('reads back blind after %s', async (tool, command) => {
    expect(await throughTool([asset, source], tool, command)).toMatchObject({
      detected: true,
      bitErrors: 0,
      message,
    });
  });
});

// gltfpack's simplifier to half (`-si 0.5`, seams kept) keeps the positions of the vertices it
// keeps but moves the surface's centroid and scale by a few of the radial lattice's steps: the
// reader searches for the frame the mark was made in. The vase is left out: its file's frame
// moves far more after it (docs/algorithm.md).
describe.each(assets.filter(([name]) => name !== 'GlassVaseFlowers'))('%s', (asset, source) => {
  it('reads back blind after gltfpack -si 0.5', async () => {
    const found = await throughTool([asset, source], 'gltfpack -si 0.5', (i, o) => [
      bin('gltfpack'),
      ['-i', i, '-o', o, '-si', '0.5'],
    ]);
    // Found, and within the 0.05 for a blind read after a change of connectivity (3 of
    // 64 bits): a bit whose vertices the simplifier thinned can read wrong (the Duck under this
    // key: 1).
    expect(found.detected).toBe(true);
    expect(found.bitErrors).toBeLessThanOrEqual(3);
  });
});

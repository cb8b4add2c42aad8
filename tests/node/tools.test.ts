// The web's everyday glTF tools as clients of a marked file: gltf-transform's `optimize` with its
// defaults (it welds, simplifies within its error bound and quantizes), its `simplify`, and
// gltfpack with its defaults, each run for real on a marked asset, whose copy must then read
// back blind, the mark found with 0 bit errors (the radial layer). GlassVaseFlowers shows one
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

describe.each([
  ['DamagedHelmet', join(root, 'tests', 'fixtures', 'assets', 'DamagedHelmet.glb')],
  ['Duck', join(root, 'tests', 'fixtures', 'meshes', 'Duck.glb')],
  ['GlassVaseFlowers', join(root, 'tests', 'fixtures', 'assets', 'GlassVaseFlowers.glb')],
])('%s', (asset, path) => {
  let marked: string | undefined;
  const markedFile = async () => {
    if (!marked) {
      const out = await embedFile(new Uint8Array(readFileSync(path)), `${asset}.glb`, {
        key,
        message,
      });
      marked = join(work, `${asset}.marked.glb`);
      writeFileSync(marked, out.bytes);
    }
    return marked;
  };

  it.each(tools)('reads back blind after %s', async (tool, command) => {
    const input = await markedFile();
    const output = join(work, `${asset}.${tool.replace(/\W+/g, '-')}.glb`);
    const [exe, args] = command(input, output);
    const run = spawnSync(exe, args, { encoding: 'utf8' });
    expect(run.status, run.stderr).toBe(0);
    const found = await extractFile(new Uint8Array(readFileSync(output)), 'copy.glb', {
      key,
      message,
    });
    expect(found).toMatchObject({ detected: true, bitErrors: 0, message });
    // The tool changed the connectivity: the copy is not the marked file read again.
    expect(readFileSync(output).equals(readFileSync(input))).toBe(false);
  });
});

// glTF and GLB end to end through the CLI and the library: the GLB fixtures marked and read
// back, the Khronos validator finding nothing new in any output, a .gltf with an external .bin,
// a GLB re-exported as one baked OBJ still verifying, and Draco and meshopt inputs decoded.

import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { embedFile, extractFile } from '../../dist/lib/index.js';
import { lastJson, meshmark, meshmarkOk, embedJson } from '../helpers/cli.js';
import {
  compressed,
  glbChunks,
  restored,
  glbToGltf,
  glbToObj,
  validationIssues,
} from '../helpers/gltf.js';
import { fixture } from '../helpers/paths.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-gltf-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));
const key = 'gltf passphrase';

/**
 * Checks that `output`, marked from the GLB `input`, kept its BIN chunk's length, has no
 * validator issue `input` did not have, and reads back against `input` as `message`.
 */
async function expectMarkedInPlace(input: string, output: string, message: string): Promise<void> {
  const before = readFileSync(input);
  const after = readFileSync(output);
  // The JSON chunk may grow by the padding of longer min/max numbers; the BIN chunk may not.
  expect(glbChunks(after).bin.length).toBe(glbChunks(before).bin.length);
  expect(await validationIssues(after, output)).toEqual(await validationIssues(before, input));
  const informed = lastJson(
    await meshmarkOk('extract', output, '--key', key, '--original', input, '--json'),
  );
  expect(informed).toMatchObject({ message, detected: true, evidence: 'informed' });
}

describe.each(['Duck.glb', 'CesiumMilkTruck.glb'])('%s', (name) => {
  const input = fixture(name);
  const output = join(dir, `marked-${name}`);

  it('is marked with only positions changed, stays valid and reads back', async () => {
    const embedded = await embedJson(input, output, key, 'glb-ok');
    expect(embedded).toMatchObject({ format: 'GLB', warnings: [] });
    await expectMarkedInPlace(input, output, 'glb-ok');
    if (name === 'Duck.glb') {
      const blind = lastJson(await meshmarkOk('extract', output, '--key', key, '--json'));
      expect(blind).toMatchObject({ message: 'glb-ok', detected: true, evidence: 'blind' });
    }
  });

  it('still verifies against the original after a re-export to one baked OBJ', async () => {
    const obj = join(dir, `${name}.baked.obj`);
    writeFileSync(obj, await glbToObj(readFileSync(output)));
    const found = lastJson(
      await meshmarkOk('extract', obj, '--key', key, '--original', input, '--json'),
    );
    expect(found).toMatchObject({ message: 'glb-ok', detected: true });
  });
});

it('BoxTextured (24 vertices) is too small, says how much it could carry, writes nothing', async () => {
  const out = join(dir, 'box.glb');
  const run = await meshmark(
    'embed',
    fixture('BoxTextured.glb'),
    out,
    '--key',
    key,
    '--message',
    'x',
  );
  expect(run.code).toBe(1);
  expect(run.stderr).toMatch(
    /BoxTextured\.glb: the mesh is too small to carry a 64-bit mark \(it could carry \d+ bits?\)/,
  );
  expect(existsSync(out)).toBe(false);
});

describe('.gltf with an external .bin', () => {
  const folder = mkdtempSync(join(dir, 'ext-'));
  const { gltf, bin } = glbToGltf(readFileSync(fixture('Duck.glb')), 'duck data.bin');
  const input = join(folder, 'duck.gltf');
  writeFileSync(input, gltf);
  writeFileSync(join(folder, 'duck data.bin'), bin);

  it('writes out.gltf plus out.bin, leaves the inputs alone, validates and reads back', async () => {
    const output = join(folder, 'out.gltf');
    const embedded = await embedJson(input, output, key, 'ext-bin');
    expect(embedded.outputs).toEqual([output, join(folder, 'out.bin')]);
    expect(readFileSync(input)).toEqual(Buffer.from(gltf));
    expect(readFileSync(join(folder, 'duck data.bin'))).toEqual(Buffer.from(bin));
    const json = JSON.parse(readFileSync(output, 'utf8')) as { buffers: { uri: string }[] };
    expect(json.buffers[0]!.uri).toBe('out.bin');
    expect(await validationIssues(readFileSync(output), output)).toEqual(
      await validationIssues(gltf, input),
    );
    const found = lastJson(await meshmarkOk('extract', output, '--key', key, '--json'));
    expect(found).toMatchObject({ message: 'ext-bin', detected: true });
    const informed = lastJson(
      await meshmarkOk('extract', output, '--key', key, '--original', input, '--json'),
    );
    expect(informed).toMatchObject({ message: 'ext-bin', detected: true, evidence: 'informed' });
  });

  it('a missing .bin is an error naming it, and nothing is written', async () => {
    const lonely = mkdtempSync(join(dir, 'lonely-'));
    writeFileSync(join(lonely, 'duck.gltf'), gltf);
    const run = await meshmark(
      'embed',
      join(lonely, 'duck.gltf'),
      join(lonely, 'out.gltf'),
      '--key',
      key,
      '--message',
      'x',
    );
    expect(run.code).toBe(1);
    expect(run.stderr).toContain("'duck data.bin'");
    expect(readdirSync(lonely)).toEqual(['duck.gltf']);
  });

  it('refuses an output that would overwrite an input', async () => {
    const run = await meshmark(
      'embed',
      input,
      join(folder, 'duck data.gltf'),
      '--key',
      key,
      '--message',
      'x',
    );
    expect(run.code).toBe(1);
    expect(run.stderr).toMatch(/overwrite|a file this glTF reads/);
  });
});

describe.each([
  { how: 'draco', extension: 'KHR_draco_mesh_compression' },
  { how: 'meshopt', extension: 'EXT_meshopt_compression' },
] as const)('$extension input', ({ how, extension }) => {
  it('is decoded, marked, written uncompressed and says so', async () => {
    const input = await compressed(readFileSync(fixture('Duck.glb')), how);
    expect(JSON.stringify(glbChunks(input).json)).toContain(extension);
    const { bytes, report } = await embedFile(input, `duck-${how}.glb`, { key, message: how });
    expect(report.warnings.join(' ')).toContain(`(${extension}); it was decoded`);
    expect(report.warnings.join(' ')).toContain('written uncompressed');
    expect(JSON.stringify(glbChunks(bytes).json)).not.toContain(extension);
    const path = join(dir, `${how}-marked.glb`);
    writeFileSync(path, bytes);
    // Nothing new compared with the input (glTF-Transform's meshopt filter itself stores
    // normals as bytes without declaring KHR_mesh_quantization; the decoded copy inherits it).
    const before = await validationIssues(input, join(dir, `duck-${how}.glb`));
    const after = await validationIssues(bytes, path);
    expect(after.filter((i) => !before.includes(i))).toEqual([]);
    const found = await extractFile(bytes, `duck-${how}.glb`, {
      key,
      original: { bytes: input, name: `duck-${how}.glb` },
    });
    expect(found).toMatchObject({ message: how, detected: true });
  });
});

describe.each([
  { how: 'meshopt', extension: 'EXT_meshopt_compression', exact: true },
  { how: 'draco', extension: 'KHR_draco_mesh_compression', exact: false },
] as const)('re-compression with $how', ({ how, extension, exact }) => {
  it('compresses the marked file, reads it back and reports how the mark fared', async () => {
    const input = readFileSync(fixture('Duck.glb'));
    const { bytes, report } = await embedFile(input, 'Duck.glb', {
      key,
      message: 'squeeze',
      recompress: how,
    });
    expect(JSON.stringify(glbChunks(bytes).json)).toContain(extension);
    const note = report.warnings.join(' ');
    expect(note).toMatch(/re-compressed with/);
    // The note must tell the truth about what the compressed file holds.
    const found = await extractFile(bytes, 'Duck.glb', {
      key,
      message: 'squeeze',
      original: { bytes: input, name: 'Duck.glb' },
    });
    expect(found.detected).toBe(true);
    if (exact) expect(found.bitErrors).toBe(0);
    expect(note.includes('reads back exactly')).toBe(
      found.bitErrors === 0 && note.includes('0 bit errors read alone'),
    );
    const path = join(dir, `recompressed-${how}.glb`);
    writeFileSync(path, bytes);
    const before = await validationIssues(input, fixture('Duck.glb'));
    expect((await validationIssues(bytes, path)).filter((i) => !before.includes(i))).toEqual([]);
  });

  it('is refused for a non-glTF output', async () => {
    await expect(
      embedFile(readFileSync(fixture('spot.obj')), 'spot.obj', {
        key,
        message: 'x',
        recompress: how,
      }),
    ).rejects.toThrow(/re-compression needs a glTF output/);
  });
});

describe.each(['quantized', 'sparse'] as const)('%s POSITION (built from the Duck)', (variant) => {
  it('is marked in place, stays valid and reads back', async () => {
    const input = join(dir, `duck-${variant}.glb`);
    const output = join(dir, `duck-${variant}.marked.glb`);
    writeFileSync(input, await restored(readFileSync(fixture('Duck.glb')), variant));
    const embedded = await embedJson(input, output, key, variant.slice(0, 8));
    if (variant === 'quantized') {
      expect(embedded.quantization).toMatchObject({ bits: 16, informedBitErrors: 0 });
    }
    await expectMarkedInPlace(input, output, variant.slice(0, 8));
  });
});

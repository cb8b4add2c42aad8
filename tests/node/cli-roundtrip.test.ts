// The CLI contract on real fixture meshes: embed, then extract blind and against the original
// gives back the exact payload; a wrong key is not detected; --message counts zero bit errors;
// the output is the input with only vertex positions changed.

import { randomBytes } from 'node:crypto';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { lastJson, meshmarkOk, embedJson } from '../helpers/cli.js';
import { fixture } from '../helpers/paths.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-cli-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** Lines of an OBJ that are not vertex positions: the writer must leave them byte for byte. */
function nonVertexLines(path: string): string[] {
  return readFileSync(path, 'utf8')
    .split('\n')
    .filter((line) => !/^\s*v\s/.test(line));
}

describe.each(['spot.obj', 'cow.obj', 'fandisk.obj'])('%s', (mesh) => {
  const input = fixture(mesh);
  const output = join(dir, `marked-${mesh}`);
  const payload = randomBytes(8).toString('hex');
  const key = randomBytes(9).toString('base64');
  let embedded: Record<string, unknown>;

  beforeAll(async () => {
    embedded = await embedJson(input, output, key, `hex:${payload}`);
  });

  it('embed --json reports capacity, distortion, time and paths', () => {
    expect(embedded).toMatchObject({ payload, input, output, format: 'OBJ' });
    for (const field of [
      'capacity',
      'mrmsPercent',
      'hausdorffPercent',
      'seconds',
      'patches',
      'vertices',
    ]) {
      expect(typeof embedded[field], field).toBe('number');
    }
    expect(embedded.capacity as number).toBeGreaterThan(0);
    expect(embedded.mrmsPercent as number).toBeGreaterThan(0);
    expect(embedded.hausdorffPercent as number).toBeGreaterThanOrEqual(
      embedded.mrmsPercent as number,
    );
  });

  it('writes the same file with only vertex positions changed', () => {
    expect(nonVertexLines(output)).toEqual(nonVertexLines(input));
    expect(readFileSync(output, 'utf8')).not.toEqual(readFileSync(input, 'utf8'));
  });

  it('blind extraction reads the exact payload', async () => {
    const x = lastJson(await meshmarkOk('extract', output, '--key', key, '--json'));
    expect(x).toMatchObject({ payload, detected: true, evidence: 'blind' });
    expect(x.pValue as number).toBeLessThan(1e-3);
  });

  it('informed extraction (--original) reads the exact payload', async () => {
    const x = lastJson(
      await meshmarkOk('extract', output, '--key', key, '--original', input, '--json'),
    );
    expect(x).toMatchObject({ payload, detected: true, evidence: 'informed', original: input });
  });

  it('a wrong key is not detected', async () => {
    const x = lastJson(
      await meshmarkOk('extract', output, '--key', `wrong-${key}`, '--original', input, '--json'),
    );
    expect(x.detected).toBe(false);
    expect(x.payload).not.toBe(payload);
  });

  it('--message counts zero bit errors', async () => {
    const x = lastJson(
      await meshmarkOk('extract', output, '--key', key, '--message', `hex:${payload}`, '--json'),
    );
    expect(x).toMatchObject({ bitErrors: 0, detected: true });
  });
});

describe('text messages and the human summary', () => {
  const input = fixture('spot.obj');
  const output = join(dir, 'spot.text.obj');

  it('a text message comes back as text, in plain words without --json', async () => {
    const embed = await meshmarkOk(
      'embed',
      input,
      output,
      '--key',
      'pass phrase',
      '--message',
      'buyer42',
    );
    expect(embed.stdout).toContain(`marked ${input} -> ${output}`);
    expect(embed.stdout).toMatch(/capacity \d+ carriers/);
    expect(embed.stdout).toMatch(/MRMS .* %/);

    const found = await meshmarkOk('extract', output, '--key', 'pass phrase');
    expect(found.stdout).toContain(`${output}: mark found`);
    expect(found.stdout).toContain('message "buyer42"');

    const json = lastJson(await meshmarkOk('extract', output, '--key', 'pass phrase', '--json'));
    expect(json).toMatchObject({ message: 'buyer42', detected: true });
  });

  it('an unmarked original is not detected', async () => {
    const clean = await meshmarkOk('extract', input, '--key', 'pass phrase');
    expect(clean.stdout).toContain('no mark found for this key');
  });
});

// `meshmark attack` on a real mesh: the same seed gives the same file, vertex-only attacks keep
// the file's other lines, topology attacks write a new file in the format the output names, a
// marked copy damaged by the CLI still verifies, and bad requests exit 1 with nothing written.

import { existsSync, mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { lastJson, meshmark, meshmarkOk } from '../helpers/cli.js';
import { fixture } from '../helpers/paths.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-attack-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));
const spot = fixture('spot.obj');
const KEY = 'attack test key';

const nonVertexLines = (path: string): string[] =>
  readFileSync(path, 'utf8')
    .split('\n')
    .filter((line) => !line.startsWith('v '));

describe('meshmark attack', () => {
  const marked = join(dir, 'spot.marked.obj');
  beforeAll(async () => {
    await meshmarkOk('embed', spot, marked, '--key', KEY, '--message', 'attack!');
  });

  it('is deterministic for a seed and differs between seeds', async () => {
    const [a, b, c] = ['a.obj', 'b.obj', 'c.obj'].map((n) => join(dir, n)) as [
      string,
      string,
      string,
    ];
    await meshmarkOk('attack', 'noise', '0.3', spot, a, '--seed', '5');
    await meshmarkOk('attack', 'noise', '0.3', spot, b, '--seed', '5');
    await meshmarkOk('attack', 'noise', '0.3', spot, c, '--seed', '6');
    expect(readFileSync(a).equals(readFileSync(b))).toBe(true);
    expect(readFileSync(a).equals(readFileSync(c))).toBe(false);
    expect(nonVertexLines(a)).toEqual(nonVertexLines(spot));
  });

  it('writes topology attacks as a new file of the output extension', async () => {
    const out = join(dir, 'simplified.ply');
    const report = lastJson(
      await meshmarkOk('attack', 'simplify', '50', spot, out, '--json', '--seed', '1'),
    );
    expect(report).toMatchObject({ attack: 'simplify', level: 50, format: 'PLY', inPlace: false });
    const faces = report.inputFaces as number;
    expect(report.faces as number).toBeLessThan(faces * 0.55);
    expect(report.faces as number).toBeGreaterThan(faces * 0.45);
    expect(readFileSync(out).subarray(0, 4).toString()).toBe('ply\n');
  });

  it('damages a marked copy that informed extraction still reads', async () => {
    const attacked = join(dir, 'moved.obj');
    await meshmarkOk('attack', 'similarity', '0', marked, attacked, '--seed', '3');
    const report = lastJson(
      await meshmarkOk(
        'extract',
        attacked,
        '--key',
        KEY,
        '--original',
        spot,
        '--message',
        'attack!',
        '--json',
      ),
    );
    expect(report).toMatchObject({ detected: true, bitErrors: 0, evidence: 'informed' });
  });

  it.each([
    [['attack', 'melt', '1', spot, 'x.obj'], /unknown attack 'melt'/],
    [['attack', 'quantize', '7.5', spot, 'x.obj'], /whole number/],
    [['attack', 'noise', 'lots', spot, 'x.obj'], /LEVEL must be a number/],
    [['attack', 'noise', '0.1', spot, 'x.xyz'], /cannot tell the output format/],
    [['attack', 'noise', '0.1', join(dir, 'missing.obj'), 'x.obj'], /missing\.obj: cannot read/],
    [['attack', 'noise', '0.1', spot], /missing OUTPUT/],
  ])('refuses %j', async (args, message) => {
    const before = readdirSync(dir).length;
    const run = await meshmark(...args.map((a) => (a.startsWith('x.') ? join(dir, a) : a)));
    expect(run.code).toBe(1);
    expect(run.stderr).toMatch(message);
    expect(run.stderr.trim().split('\n')).toHaveLength(1);
    expect(readdirSync(dir).length).toBe(before);
    expect(existsSync(join(dir, 'x.obj'))).toBe(false);
  });

  it('has its own help', async () => {
    const run = await meshmarkOk('attack', '--help');
    expect(run.stdout).toMatch(/Usage: meshmark attack NAME LEVEL INPUT OUTPUT/);
    expect(run.stdout).toMatch(/simplify P/);
  });
});

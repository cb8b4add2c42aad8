// A measurement, not a check (set MESHMARK_BATCH_SPEED=1 to run it; it takes about a minute):
// 100 recipient copies of the Stanford bunny through the CLI against one `meshmark embed`, and
// where a copy's time goes (the core's "mark" and "write" phases, then the CLI's hashing and file
// write). Issue 6 wants the 100 copies in under 10x the time of one.

import { createHash } from 'node:crypto';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { prepareFile } from '../../dist/lib/batch.js';
import { lastJson, meshmarkOk } from '../helpers/cli.js';
import { fixture } from '../helpers/paths.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-speed-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));
const bunny = fixture('stanford-bunny.obj');

describe.runIf(process.env.MESHMARK_BATCH_SPEED === '1')('batch speed on the bunny', () => {
  it('100 copies against one', { timeout: 600_000 }, async () => {
    const csv = join(dir, 'hundred.csv');
    writeFileSync(csv, `id\n${Array.from({ length: 100 }, (_, i) => `buyer-${i}`).join('\n')}\n`);
    let t = performance.now();
    const one = lastJson(
      await meshmarkOk(
        'embed',
        bunny,
        join(dir, 'one.obj'),
        '--key',
        'k',
        '--message',
        'one',
        '--json',
      ),
    );
    const oneWall = (performance.now() - t) / 1000;
    t = performance.now();
    const many = lastJson(
      await meshmarkOk(
        'embed',
        bunny,
        '--key',
        'k',
        '--recipients',
        csv,
        '--out-dir',
        join(dir, 'out'),
        '--json',
      ),
    );
    const manyWall = (performance.now() - t) / 1000;
    const [s1, s100, prep] = [one.seconds, many.seconds, many.prepareSeconds] as number[];
    console.log(
      `one copy: ${s1!.toFixed(2)} s (process ${oneWall.toFixed(2)} s); 100 copies: ` +
        `${s100!.toFixed(2)} s (process ${manyWall.toFixed(2)} s), of which preparing ` +
        `${prep!.toFixed(2)} s, then ${((s100! - prep!) / 100).toFixed(3)} s a copy; ratio ` +
        `${(s100! / s1!).toFixed(1)}x (process ${(manyWall / oneWall).toFixed(1)}x)`,
    );

    // Where one copy's time goes, from the core's progress callbacks.
    const prepared = await prepareFile(new Uint8Array(readFileSync(bunny)), 'stanford-bunny.obj');
    const phases: Record<string, number> = {};
    for (let i = 0; i < 5; i++) {
      let last = performance.now();
      let phase = '';
      const tick = (p: string): void => {
        const now = performance.now();
        if (phase !== '') phases[phase] = (phases[phase] ?? 0) + (now - last) / 5;
        [phase, last] = [p, now];
      };
      const { bytes } = await prepared.embedCopy({
        key: 'k',
        message: `c${i}`,
        outputName: 'x.obj',
        progress: tick,
      });
      tick('sha256 + file write');
      createHash('sha256').update(bytes).digest('hex');
      writeFileSync(join(dir, 'x.obj'), bytes);
      tick('');
    }
    prepared.free();
    const ms = Object.entries(phases).map(([p, v]) => `${p} ${v.toFixed(0)} ms`);
    console.log(`a copy (mean of 5): ${ms.join(', ')}`);
    expect(s100).toBeGreaterThan(0);
  });
});

// The CLI on every format it reads: spot converted to ASCII OFF, binary PLY and binary STL is
// marked, written back in its own format (header kept; binary files keep their size), and read.

import { randomBytes } from 'node:crypto';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { lastJson, meshmarkOk, embedJson } from '../helpers/cli.js';
import { plyHeaderLength, readObj, toOff, toPly, toStl } from '../helpers/convert.js';
import { fixture } from '../helpers/paths.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-formats-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));
const spot = readObj(fixture('spot.obj'));

const ply = toPly(spot);

// `kept`: how many leading bytes (the header) the marked file must share with the input.
describe.each([
  { format: 'OFF', ext: 'off', bytes: toOff(spot), kept: 'OFF\n'.length },
  { format: 'PLY', ext: 'ply', bytes: ply, kept: plyHeaderLength(ply) },
  { format: 'STL', ext: 'stl', bytes: toStl(spot), kept: 84 },
])('$format', ({ format, ext, bytes, kept }) => {
  it(`embeds into a .${ext} file and reads the payload back from it`, async () => {
    const input = join(dir, `spot.${ext}`);
    const output = join(dir, `spot.marked.${ext}`);
    writeFileSync(input, bytes);
    const payload = randomBytes(8).toString('hex');
    const key = `key for ${ext}`;

    const embedded = await embedJson(input, output, key, `hex:${payload}`);
    expect(embedded).toMatchObject({ format, payload });

    const marked = readFileSync(output);
    if (format !== 'OFF') expect(marked.length).toBe(bytes.length); // coordinates rewritten in place
    expect(marked.subarray(0, kept)).toEqual(Buffer.from(bytes.subarray(0, kept)));
    expect(marked.equals(Buffer.from(bytes))).toBe(false);

    const found = lastJson(await meshmarkOk('extract', output, '--key', key, '--json'));
    expect(found).toMatchObject({ payload, detected: true });
  });
});

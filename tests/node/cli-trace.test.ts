// Tracing through the built CLI (issue 20): 50 buyers' copies of cow.obj marked by batch mode with
// derived payloads; a leaked copy under noise is named, a vertex-wise mean of two copies names only
// its colluders, an unmarked file and a wrong key name nobody, and an old-style manifest (the id
// as text for payload, no payloadKind) still traces its buyer; and the owner's own mark is found
// by the test of --message where its bits do not all read back.

import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { lastJson, meshmarkOk } from '../helpers/cli.js';
import { fixture } from '../helpers/paths.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-trace-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));
const key = 'shop passphrase';
const cow = fixture('cow.obj');
const ids = Array.from({ length: 50 }, (_, i) => `buyer${String(i).padStart(4, '0')}`);
const out = join(dir, 'copies');
const manifest = join(out, 'recipients.json');
const csv = join(dir, 'buyers.csv');
const copy = (id: string): string => join(out, `cow.${id}.obj`);

interface Trace {
  evidence: string;
  recipients: number;
  falseAccusationBound: number;
  named: string[];
  results: { id: string; pValue: number; listPValue: number; named: boolean; derived: boolean }[];
  warnings: string[];
}

/** `extract SUSPECT --key K --recipients LIST --json [more]`, its trace. */
async function trace(suspect: string, list: string, k = key, ...more: string[]): Promise<Trace> {
  const x = lastJson(
    await meshmarkOk('extract', suspect, '--key', k, '--recipients', list, '--json', ...more),
  );
  return x.trace as Trace;
}

/** The vertex-wise mean of two OBJ files with the same vertices (what two colluders can do). */
function meanObj(a: string, b: string, outPath: string): void {
  const la = readFileSync(a, 'utf8').split('\n');
  const lb = readFileSync(b, 'utf8').split('\n');
  const mean = la.map((line, i) => {
    if (!line.startsWith('v ')) return line;
    const p = line.trim().split(/\s+/).slice(1).map(Number);
    const q = lb[i]!.trim().split(/\s+/).slice(1).map(Number);
    return `v ${p.map((x, k) => ((x + q[k]!) / 2).toPrecision(10)).join(' ')}`;
  });
  writeFileSync(outPath, mean.join('\n'));
}

beforeAll(async () => {
  writeFileSync(csv, `id\n${ids.join('\n')}\n`);
  await meshmarkOk('embed', cow, '--key', key, '--recipients', csv, '--out-dir', out);
});

describe('batch copies carry derived payloads', () => {
  it('the manifest records payloadKind "derived" and distinct payloads', () => {
    const m = JSON.parse(readFileSync(manifest, 'utf8')) as {
      copies: { id: string; payload: string; payloadKind: string; message: string }[];
    };
    expect(m.copies.map((c) => c.id)).toEqual(ids);
    for (const c of m.copies) {
      expect(c.payloadKind).toBe('derived');
      expect(c.message).toBe(`hex:${c.payload}`);
    }
    expect(new Set(m.copies.map((c) => c.payload)).size).toBe(ids.length);
    // Not the id as text, and neighbouring ids are far apart.
    const bits = (a: string, b: string): number =>
      [...(BigInt(`0x${a}`) ^ BigInt(`0x${b}`)).toString(2)].filter((c) => c === '1').length;
    expect(bits(m.copies[1]!.payload, m.copies[11]!.payload)).toBeGreaterThan(12);
  });
});

describe('tracing 50 buyers', () => {
  it('names the buyer of a single copy leaked under noise 0.1, and nobody else', async () => {
    const leak = join(dir, 'leak.obj');
    await meshmarkOk('attack', 'noise', '0.1', copy('buyer0017'), leak);
    for (const list of [manifest, csv]) {
      const t = await trace(leak, list, key, '--original', cow);
      expect(t).toMatchObject({ evidence: 'informed', recipients: 50, named: ['buyer0017'] });
      expect(t.falseAccusationBound).toBe(1e-6);
      expect(t.results).toHaveLength(50);
      expect(t.results[0]!.listPValue).toBeLessThanOrEqual(1e-6);
      expect(t.results.filter((r) => r.named).map((r) => r.id)).toEqual(['buyer0017']);
    }
    const words = await meshmarkOk(
      'extract',
      leak,
      '--key',
      key,
      '--original',
      cow,
      '--recipients',
      manifest,
    );
    expect(words.stdout).toMatch(/leaked by buyer0017 \(p-value [0-9.e-]+, [0-9.e-]+ over the 50/);
    expect(words.stdout).not.toMatch(/buyer00(?!17)/);
  });

  it('the clean copy is named blind too, and the report lists every recipient', async () => {
    const html = join(dir, 'clean.html');
    const json = join(dir, 'clean.json');
    const t = await trace(copy('buyer0031'), manifest, key, '--report', json);
    expect(t).toMatchObject({ evidence: 'blind', named: ['buyer0031'] });
    await meshmarkOk(
      'extract',
      copy('buyer0031'),
      '--key',
      key,
      '--recipients',
      manifest,
      '--report',
      html,
    );
    const page = readFileSync(html, 'utf8');
    expect(page).toContain('This copy was leaked by buyer0031.');
    for (const id of ids) expect(page).toContain(`<td>${id}</td>`);
    const record = JSON.parse(readFileSync(json, 'utf8')) as {
      verdict: { headline: string; found: boolean };
      result: { trace: Trace };
      files: { recipients: { name: string } };
    };
    expect(record.verdict).toMatchObject({
      found: true,
      headline: 'This copy was leaked by buyer0031.',
    });
    expect(record.result.trace.results).toHaveLength(50);
    expect(record.files.recipients.name).toBe(manifest);
  });

  it('a vertex-wise mean of two buyers copies names colluders only', async () => {
    const mean = join(dir, 'mean.obj');
    meanObj(copy('buyer0003'), copy('buyer0049'), mean);
    const colluders = ['buyer0003', 'buyer0049'];
    const informed = await trace(mean, manifest, key, '--original', cow);
    expect(informed.named.length).toBeGreaterThan(0);
    for (const id of informed.named) expect(colluders).toContain(id);
    const blind = await trace(mean, manifest);
    for (const id of blind.named) expect(colluders).toContain(id);
    const words = await meshmarkOk(
      'extract',
      mean,
      '--key',
      key,
      '--original',
      cow,
      '--recipients',
      csv,
    );
    const innocents = ids.filter((id) => !colluders.includes(id));
    for (const id of innocents) expect(words.stdout).not.toContain(id);
  });

  it('an unmarked file and a wrong key name nobody', async () => {
    for (const [suspect, k, more] of [
      [cow, key, []],
      [cow, key, ['--original', cow]],
      [copy('buyer0005'), `not ${key}`, []],
      [copy('buyer0005'), `not ${key}`, ['--original', cow]],
    ] as const) {
      const t = await trace(suspect, manifest, k, ...more);
      expect(t.named).toEqual([]);
      expect(t.results.every((r) => !r.named && r.listPValue > 1e-6)).toBe(true);
    }
    const words = await meshmarkOk('extract', cow, '--key', key, '--recipients', manifest);
    expect(words.stdout).toMatch(/none of the 50 recipients in .*recipients\.json can be named/);
  });
});

describe('an old-style manifest', () => {
  it('traces a copy whose payload is its id as text (no payloadKind)', async () => {
    const old = ['alice', 'bob', 'carol', 'dave', 'erin', 'frank'];
    const hex = (text: string): string => Buffer.from(text).toString('hex').padEnd(16, '0');
    const marked = join(dir, 'cow.carol.obj');
    await meshmarkOk('embed', cow, marked, '--key', key, '--message', 'carol');
    const path = join(dir, 'old-recipients.json');
    writeFileSync(
      path,
      JSON.stringify({
        tool: 'meshmark command line',
        copies: old.map((id, i) => ({
          id,
          line: i + 2,
          message: id,
          payload: hex(id),
          file: `cow.${id}.obj`,
        })),
      }),
    );
    for (const more of [[], ['--original', cow]]) {
      const t = await trace(marked, path, key, ...more);
      expect(t.named).toEqual(['carol']);
      expect(t.results.every((r) => !r.derived)).toBe(true);
      expect(t.warnings.join(' ')).toMatch(/message of their own/);
    }
    // The same list written from today's batch would say payloadKind; a derived entry of an
    // old manifest (no payloadKind, payload derived under the key) is read as derived.
    const current = JSON.parse(readFileSync(manifest, 'utf8')) as {
      copies: Record<string, unknown>[];
    };
    for (const c of current.copies) delete c.payloadKind;
    const stripped = join(dir, 'stripped.json');
    writeFileSync(stripped, JSON.stringify(current));
    const t = await trace(copy('buyer0042'), stripped);
    expect(t.named).toEqual(['buyer0042']);
    expect(t.results.every((r) => r.derived)).toBe(true);
  });
});

describe("the owner's own mark", () => {
  it('is reported present by the test of --message where its bits do not all read back', async () => {
    const marked = join(dir, 'cow.owner.obj');
    const noisy = join(dir, 'cow.owner.noisy.obj');
    await meshmarkOk('embed', cow, marked, '--key', key, '--message', 'owner');
    await meshmarkOk('attack', 'noise', '0.2', marked, noisy);
    const args = ['extract', noisy, '--key', key, '--original', cow, '--message', 'owner'];
    const x = lastJson(await meshmarkOk(...args, '--json'));
    expect(x).toMatchObject({ messageFound: true, detected: true, evidence: 'informed' });
    expect(x.bitErrors as number).toBeGreaterThan(0);
    expect(x.messagePValue as number).toBeLessThan(1e-6);
    const report = join(dir, 'owner.json');
    const words = await meshmarkOk(...args, '--report', report);
    expect(words.stdout).toMatch(/: mark of --message found \(p-value [0-9.e-]+, informed\)/);
    expect(words.stdout).toMatch(
      /the owner's mark "owner" is present .*, though \d+ of its 64 bits/,
    );
    const verdict = (JSON.parse(readFileSync(report, 'utf8')) as { verdict: object }).verdict;
    expect(verdict).toMatchObject({
      found: true,
      headline: "Marked: the owner's mark “owner” is in this model.",
    });
  });
});

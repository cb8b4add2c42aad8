// Batch marking through the built CLI on real meshes: one copy per recipient of a CSV, each
// reading back as its recipient's payload (derived from the key and the id, or the CSV's message);
// extract --recipients tracing the right copy from the CSV or the manifest (and nobody for an
// unmarked mesh); --report files; CSV mistakes and write failures leaving nothing.

import { createHash } from 'node:crypto';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync } from 'node:fs';
import { writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { lastJson, meshmark, meshmarkOk } from '../helpers/cli.js';
import { glbToGltf } from '../helpers/gltf.js';
import { fixture } from '../helpers/paths.js';
import { recipientMessage } from '../../web/lib/recipients.js';

const dir = mkdtempSync(join(tmpdir(), 'meshmark-batch-'));
afterAll(() => rmSync(dir, { recursive: true, force: true }));
const key = 'shop passphrase';

/** `embed INPUT --key KEY --recipients CSV --out-dir OUT`, then `more`. */
const batchArgs = (input: string, csv: string, out: string, ...more: string[]): string[] => [
  'embed',
  input,
  '--key',
  key,
  '--recipients',
  csv,
  '--out-dir',
  out,
  ...more,
];

/** `extract SUSPECT --key KEY --recipients CSV`, then `more`. */
const namingArgs = (suspect: string, csv: string, ...more: string[]): string[] => [
  'extract',
  suspect,
  '--key',
  key,
  '--recipients',
  csv,
  ...more,
];

const sha256 = (bytes: Uint8Array): string => createHash('sha256').update(bytes).digest('hex');

/** A CSV with a BOM, CRLF line ends, a blank line, quotes and an extra column. */
const CSV =
  '\uFEFFid,email,message\r\n' +
  'alice,alice@example.com,\r\n' +
  '"Bob ""B"" Smith",bob@example.com,\r\n' +
  '\r\n' +
  'carol@example.com,,\r\n' +
  'dave,"dave, the fourth",hex:00000000000000D4\r\n';

/**
 * Each copy's file and payload: derived from the key and the id by the core (filled in from its
 * recipientMessage before the tests), or the CSV's message.
 */
const EXPECTED: Record<string, { payload: string; payloadKind: string; file: string }> = {
  alice: { payload: '', payloadKind: 'derived', file: 'cow.alice.obj' },
  'Bob "B" Smith': { payload: '', payloadKind: 'derived', file: 'cow.Bob_B_Smith.obj' },
  'carol@example.com': { payload: '', payloadKind: 'derived', file: 'cow.carol_example.com.obj' },
  dave: { payload: '00000000000000d4', payloadKind: 'message', file: 'cow.dave.obj' },
};
beforeAll(async () => {
  for (const [id, e] of Object.entries(EXPECTED)) {
    if (e.payloadKind === 'derived') e.payload = (await recipientMessage(key, id)).slice(4);
  }
});

describe('embed --recipients on cow.obj', () => {
  const csv = join(dir, 'buyers.csv');
  const out = join(dir, 'out');
  let batch: Record<string, unknown>;
  let stderr: string;

  beforeAll(async () => {
    writeFileSync(csv, CSV);
    const run = await meshmarkOk(...batchArgs(fixture('cow.obj'), csv, out, '--json'));
    batch = lastJson(run);
    stderr = run.stderr;
  });

  it('writes one copy per recipient, named by its id, and a manifest that matches the files', () => {
    const manifest = JSON.parse(readFileSync(join(out, 'recipients.json'), 'utf8')) as {
      passphrase: string;
      copies: { id: string; file: string; payload: string; sha256: string; line: number }[];
    };
    expect(readdirSync(out).sort()).toEqual(
      [...Object.values(EXPECTED).map((e) => e.file), 'recipients.json'].sort(),
    );
    expect(manifest.copies.map((c) => [c.id, c.line])).toEqual([
      ['alice', 2],
      ['Bob "B" Smith', 3],
      ['carol@example.com', 5],
      ['dave', 6],
    ]);
    for (const c of manifest.copies) {
      expect(c).toMatchObject(EXPECTED[c.id]!);
      expect(c.sha256).toBe(sha256(readFileSync(join(out, c.file))));
    }
    expect(JSON.stringify(manifest)).not.toContain(key);
    const copies = batch.copies as { id: string; file: string; payload: string }[];
    expect(copies.map((c) => c.file)).toEqual(manifest.copies.map((c) => join(out, c.file)));
    expect(batch).toMatchObject({ manifest: join(out, 'recipients.json'), scheme: 'robust' });
    expect(typeof batch.seconds).toBe('number');
  });

  it('shows no progress bar when stderr is not a terminal', () => {
    expect(stderr).toBe('');
  });

  it.each(Object.entries(EXPECTED))(
    'the copy for %s reads back blind as its payload',
    async (_id, e) => {
      const x = lastJson(await meshmarkOk('extract', join(out, e.file), '--key', key, '--json'));
      expect(x).toMatchObject({ payload: e.payload, detected: true });
    },
  );

  it('extract --recipients names whose copy it is, blind and informed, from CSV or manifest', async () => {
    for (const [id, extra, list] of [
      ['carol@example.com', [], csv],
      ['Bob "B" Smith', ['--original', fixture('cow.obj')], join(out, 'recipients.json')],
      ['dave', [], csv], // an own message, read exactly
    ] as const) {
      const suspect = join(out, EXPECTED[id]!.file);
      const x = lastJson(await meshmarkOk(...namingArgs(suspect, list, ...extra, '--json')));
      expect(x).toMatchObject({ recipientsFile: list, trace: { named: [id], recipients: 4 } });
      const best = (x.trace as { results: { id: string; listPValue: number }[] }).results[0]!;
      expect(best.id).toBe(id);
      expect(best.listPValue).toBeLessThan(1e-6);
      const words = await meshmarkOk(...namingArgs(suspect, list, ...extra));
      expect(words.stdout).toContain(`leaked by ${id} (p-value `);
    }
  });

  it('extract --recipients names nobody for the unmarked mesh or a wrong key', async () => {
    for (const [suspect, k] of [
      [fixture('cow.obj'), key],
      [join(out, EXPECTED.alice!.file), `not ${key}`],
    ] as const) {
      const x = lastJson(
        await meshmarkOk('extract', suspect, '--key', k, '--recipients', csv, '--json'),
      );
      expect(x).toMatchObject({ detected: false, trace: { named: [], recipients: 4 } });
    }
    const words = await meshmarkOk(...namingArgs(fixture('cow.obj'), csv));
    expect(words.stdout).toMatch(/none of the 4 recipients in .*buyers\.csv can be named/);
  });

  it('--report writes a JSON verification report with the hashes, never the passphrase', async () => {
    const suspect = join(out, EXPECTED.dave!.file);
    const report = join(dir, 'dave.verification.json');
    const x = lastJson(await meshmarkOk(...namingArgs(suspect, csv, '--report', report, '--json')));
    expect(x.reportFile).toBe(report);
    const text = readFileSync(report, 'utf8');
    expect(text).not.toContain(key);
    const r = JSON.parse(text) as Record<string, any>; // eslint-disable-line @typescript-eslint/no-explicit-any
    expect(r.tool).toBe('meshmark command line');
    expect(new Date(r.createdAt as string).toISOString()).toBe(r.createdAt);
    expect(r.files.suspect).toEqual({
      name: suspect,
      bytes: readFileSync(suspect).length,
      sha256: sha256(readFileSync(suspect)),
    });
    expect(r.files.recipients.sha256).toBe(sha256(readFileSync(csv)));
    expect(r.parameters).toEqual({
      evidence: 'blind',
      scheme: 'robust',
      passphrase: 'given, not recorded',
    });
    expect(r.verdict.found).toBe(true);
    expect(r.verdict.headline).toBe('This copy was leaked by dave.');
    expect(r.result).toMatchObject({ payload: '00000000000000d4', trace: { named: ['dave'] } });
    expect(readdirSync(dir).filter((f) => f.endsWith('.tmp'))).toEqual([]);
  });

  it('--report FILE.html writes a self-contained page with the record inside', async () => {
    const report = join(dir, 'unmarked.html');
    await meshmarkOk(
      'extract',
      fixture('cow.obj'),
      '--key',
      key,
      '--original',
      fixture('cow.obj'),
      '--report',
      report,
    );
    const html = readFileSync(report, 'utf8');
    expect(html).toMatch(/^<!doctype html>/);
    expect(html).toContain('No mark made with this passphrase was found.');
    expect(html).not.toMatch(/<script|<link|src=/);
    expect(html).toContain(sha256(readFileSync(fixture('cow.obj'))));
    expect(html).not.toContain(key);
  });
});

describe('a bad recipients list', () => {
  const cases: [string, string, RegExp][] = [
    ['duplicate id', 'id\nalice\nbob\nalice\n', /: line 4: the id 'alice' is already on line 2$/],
    [
      'messages with the same payload',
      'id,message\nabc,abc\nxyz,hex:6162630000000000\n',
      /: line 3: 'xyz' would get the same payload .* as 'abc' on line 2$/,
    ],
    ['no id column', 'name,message\nalice,hi\n', /: line 1: the header row has no 'id' column/],
    [
      'an unclosed quote',
      'id\r\nalice\r\n"bob\r\ncarol\r\n',
      /: line 3: a quoted cell is never closed$/,
    ],
    ['an empty id', 'id,message\nalice,\n,hi\n', /: line 3: the id is empty$/],
    [
      'a message too long',
      'id,message\nalice,far too long\n',
      /: line 2: the message 'far too long' must be/,
    ],
    [
      'ids with the same file name',
      'id\na b\na/b\n',
      /: line 3: the id 'a\/b' gives the file name cow\.a_b\.obj, as 'a b' on line 2 does$/,
    ],
    ['no recipients', 'id\n\n', /: no recipients after the header$/],
  ];

  it.each(cases)(
    '%s: exit 1, the file and line named, nothing written',
    async (what, text, pattern) => {
      const csv = join(dir, `bad-${what.replace(/ /g, '-')}.csv`);
      writeFileSync(csv, text);
      const out = join(dir, `never-${what.replace(/ /g, '-')}`);
      const run = await meshmark(...batchArgs(fixture('cow.obj'), csv, out));
      expect(run.code).toBe(1);
      const line = run.stderr.trim();
      expect(line.startsWith(`meshmark: ${csv}: `)).toBe(true);
      expect(line).toMatch(pattern);
      expect(existsSync(out)).toBe(false);
      if (what === 'ids with the same file name') return; // a rule of file names, not of lists
      // extract reads the list with the same rules
      const x = await meshmark(...namingArgs(fixture('cow.obj'), csv));
      expect(x.code).toBe(1);
      expect(x.stderr.trim()).toMatch(pattern);
    },
  );

  it('a failure while writing leaves none of the copies and no manifest', async () => {
    const csv = join(dir, 'three.csv');
    writeFileSync(csv, 'id\nann\nben\ncat\n');
    const out = join(dir, 'half');
    mkdirSync(join(out, 'cow.cat.obj'), { recursive: true }); // a folder where cat's copy goes
    const run = await meshmark(...batchArgs(fixture('cow.obj'), csv, out));
    expect(run.code).toBe(1);
    expect(run.stderr.trim()).toMatch(/cow\.cat\.obj: cannot write: /);
    expect(readdirSync(out)).toEqual(['cow.cat.obj']); // as it was
  });

  it('usage mistakes are refused before anything runs', async () => {
    const csv = join(dir, 'ok.csv');
    writeFileSync(csv, 'id\nann\n');
    const input = fixture('cow.obj');
    for (const [args, pattern] of [
      [['--recipients', csv], /--out-dir is required/],
      [['--out-dir', dir], /--out-dir needs --recipients/],
      [['--recipients', csv, '--out-dir', dir, '--message', 'x'], /drop --message/],
    ] as const) {
      const run = await meshmark('embed', input, '--key', key, ...args);
      expect(run.code).toBe(1);
      expect(run.stderr).toMatch(pattern);
    }
    const manifest = join(dir, 'copies.json');
    writeFileSync(manifest, '{"copies":[{"id":"ann","payload":"0123456789abcdef"}]}');
    const again = await meshmark(...batchArgs(input, manifest, join(dir, 'never-manifest')));
    expect(again.code).toBe(1);
    expect(again.stderr).toMatch(/is a batch manifest; batch mode marks from the recipients CSV/);
    const x = await meshmark(...namingArgs(input, csv, '--message', 'x'));
    expect(x.stderr).toMatch(/--recipients and --message exclude each other/);
  });

  it('the help texts describe batch mode, --recipients and --report', async () => {
    expect((await meshmarkOk('--help')).stdout).toMatch(/--recipients CSV --out-dir DIR/);
    expect((await meshmarkOk('embed', '--help')).stdout).toMatch(/derived from SECRET and the id/);
    expect((await meshmarkOk('extract', '--help')).stdout).toMatch(/--report FILE/);
  });
});

describe('embed --recipients on glTF', () => {
  const csv = join(dir, 'two.csv');
  beforeAll(() => writeFileSync(csv, 'id\nann\nben\n'));

  it('Duck.glb: each copy is a GLB that reads back as its recipient', async () => {
    const out = join(dir, 'ducks');
    await meshmarkOk(...batchArgs(fixture('Duck.glb'), csv, out));
    expect(readdirSync(out).sort()).toEqual(['Duck.ann.glb', 'Duck.ben.glb', 'recipients.json']);
    const x = lastJson(await meshmarkOk(...namingArgs(join(out, 'Duck.ben.glb'), csv, '--json')));
    expect(x).toMatchObject({ trace: { named: ['ben'] } });
  });

  it('a .gltf with an external .bin: each copy gets its own rewritten .bin', async () => {
    const { gltf, bin } = glbToGltf(readFileSync(fixture('Duck.glb')), 'duck.bin');
    const src = join(dir, 'gltf-src');
    mkdirSync(src);
    writeFileSync(join(src, 'duck.gltf'), gltf);
    writeFileSync(join(src, 'duck.bin'), bin);
    const out = join(dir, 'gltf-out');
    const b = lastJson(await meshmarkOk(...batchArgs(join(src, 'duck.gltf'), csv, out, '--json')));
    expect(readdirSync(out).sort()).toEqual([
      'duck.ann.bin',
      'duck.ann.gltf',
      'duck.ben.bin',
      'duck.ben.gltf',
      'recipients.json',
    ]);
    expect((b.copies as { outputs: string[] }[])[1]!.outputs).toEqual([
      join(out, 'duck.ben.gltf'),
      join(out, 'duck.ben.bin'),
    ]);
    const x = lastJson(await meshmarkOk(...namingArgs(join(out, 'duck.ann.gltf'), csv, '--json')));
    expect(x).toMatchObject({ trace: { named: ['ann'] } });
  });
});

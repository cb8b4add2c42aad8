// The parts of batch marking and tracing below the CLI: the recipients CSV and manifest readers,
// the payload rule (the core's derived payloads), traceReport on hand-made soft evidence, copy
// file names, and the progress line a terminal shows.

import { describe, expect, it } from 'vitest';
import { copyFileName, safeFileId } from '../../web/lib/batch.js';
import {
  messagePayload,
  parseRecipients,
  recipientMessage,
  type Recipient,
} from '../../web/lib/recipients.js';
import type { ExtractReport } from '../../web/lib/reports.js';
import { traceReport } from '../../web/lib/trace.js';
import { progressLine } from '../../web/cli/progress.js';

describe('parseRecipients', () => {
  it('reads quotes, doubled quotes, newlines in quotes, CRLF, a BOM and blank lines', async () => {
    const text =
      '\uFEFFName,ID,Message\r\n\r\n x , alice ,\r\n"a, b","line\nbreak ""q""", o1\r\n\n';
    const list = await parseRecipients(text);
    expect(list.map((r) => [r.id, r.message, r.line])).toEqual([
      ['alice', undefined, 3], // no message: the payload derived from the id
      ['line\nbreak "q"', 'o1', 4],
    ]);
  });

  it('keeps spaces inside quotes and trims them outside', async () => {
    const [r] = await parseRecipients('id\n"  spaced  "\n');
    expect(r!.id).toBe('  spaced  ');
  });

  it.each([
    ['id\n"a"b\n', /^line 2: text after a quoted cell$/],
    ['id\na"b\n', /^line 2: a quote inside an unquoted cell$/],
    ['id\nx\n"\n\n', /^line 3: a quoted cell is never closed$/],
    ['', /^no header row and no recipients$/],
    [
      'id,message\ny,hex:00000000000000a1\nz,hex:00000000000000A1\n',
      /^line 3: 'z' would get the same payload/,
    ],
  ])('refuses %j', async (text, pattern) => {
    await expect(parseRecipients(text)).rejects.toMatchObject({
      code: 'PARSE',
      message: expect.stringMatching(pattern),
    });
  });
});

describe('the payload rule', () => {
  const key = 'shop passphrase';

  it('derives the payload from the key and the id, unless the recipient has a message', async () => {
    const alice = await recipientMessage(key, 'alice');
    expect(alice).toMatch(/^hex:[0-9a-f]{16}$/);
    expect(await recipientMessage(key, { id: 'alice' })).toBe(alice);
    expect(await recipientMessage(key, { id: 'alice', message: '' })).toBe(alice);
    expect(await recipientMessage(`not ${key}`, 'alice')).not.toBe(alice);
    expect(await recipientMessage(key, 'alicf')).not.toBe(alice);
    expect(await recipientMessage(key, { id: 'x', message: 'c42' })).toBe('c42');
    await expect(recipientMessage(key, { id: 'x', message: 'way too long' })).rejects.toMatchObject(
      { code: 'INVALID_ARGUMENT' },
    );
    await expect(recipientMessage(key, '')).rejects.toMatchObject({ code: 'INVALID_ARGUMENT' });
  });

  it('encodes messages the way the core does', () => {
    expect(messagePayload('buyer42')).toBe('6275796572343200');
    expect(messagePayload('hex:0123456789ABCDEF')).toBe('0123456789abcdef');
    expect(messagePayload('')).toBeUndefined();
    expect(messagePayload('123456789')).toBeUndefined();
  });
});

describe('parseRecipients on a batch manifest', () => {
  const key = 'shop passphrase';
  const hex = (text: string): string => Buffer.from(text).toString('hex').padEnd(16, '0');

  it('reads payloadKind: derived entries by id, own messages with their payload', async () => {
    const text = JSON.stringify({
      copies: [
        { id: 'ann', payload: 'cad1a14accd57197', payloadKind: 'derived' },
        { id: 'ben', payload: hex('ben'), message: 'ben', payloadKind: 'message' },
      ],
    });
    expect(await parseRecipients(text)).toEqual([
      { id: 'ann', line: 0 },
      { id: 'ben', message: `hex:${hex('ben')}`, line: 0 },
    ]);
  });

  it('reads an old manifest as own messages, except payloads derived under the key', async () => {
    const derived = (await recipientMessage(key, 'cat')).slice(4);
    const text = `\uFEFF${JSON.stringify({
      copies: [
        { id: 'ann', payload: hex('ann'), message: 'ann' },
        { id: 'cat', payload: derived, message: `hex:${derived}` },
      ],
    })}`;
    expect(await parseRecipients(text, { key })).toEqual([
      { id: 'ann', message: `hex:${hex('ann')}`, line: 0 },
      { id: 'cat', line: 0 },
    ]);
    // Without the key, nothing tells a derived payload: read as the message it carries.
    expect((await parseRecipients(text))[1]).toEqual({
      id: 'cat',
      message: `hex:${derived}`,
      line: 0,
    });
  });

  it.each([
    ['{"tool":"x"}', /no 'copies' list/],
    ['{"copies":[{"payload":"00"}]}', /^copies\[0\]: an entry without an id$/],
    ['{"copies":[{"id":"a","payload":"00"}]}', /^copies\[0\]: 'a' has no payload/],
    [
      '{"copies":[{"id":"a","payload":"0000000000000001","payloadKind":"x"}]}',
      /unknown payloadKind "x"/,
    ],
    [
      '{"copies":[{"id":"a","payload":"0000000000000001","payloadKind":"derived"},{"id":"a","payload":"0000000000000002","payloadKind":"derived"}]}',
      /^copies\[1\]: the id 'a' is already at copies\[0\]$/,
    ],
    ['{"copies":[]}', /lists no copies/],
    ['{"copies":', /not a batch manifest/],
  ])('refuses %s', async (text, pattern) => {
    await expect(parseRecipients(text)).rejects.toMatchObject({
      code: 'PARSE',
      message: expect.stringMatching(pattern),
    });
  });
});

describe('traceReport', () => {
  const key = 'shop passphrase';
  const ids = Array.from({ length: 20 }, (_, i) => `buyer${i}`);
  const list: Recipient[] = ids.map((id, i) => ({ id, line: i + 2 }));

  /** A blind report whose soft evidence reads exactly `payload` (64 values of ±1). */
  const reading = (payload: string, scale = 1): ExtractReport => {
    const bits = BigInt(`0x${payload}`);
    const values = Array.from({ length: 64 }, (_, b) =>
      ((bits >> BigInt(63 - b)) & 1n) === 1n ? scale : -scale,
    );
    return {
      payload,
      message: null,
      detected: true,
      pValue: 1e-20,
      evidence: 'blind',
      scheme: 'robust',
      carriers: 100,
      erasedBits: 0,
      soft: { layer: 'blind', values, weight: 1 },
    };
  };

  it('names the recipient whose derived payload the evidence reads, with the list bound', async () => {
    const payload = (await recipientMessage(key, 'buyer7')).slice(4);
    const t = await traceReport(reading(payload), list, { key });
    expect(t).toMatchObject({ evidence: 'blind', recipients: 20, falseAccusationBound: 1e-6 });
    expect(t.named).toEqual(['buyer7']);
    expect(t.results[0]).toMatchObject({ id: 'buyer7', derived: true, named: true, payload });
    expect(t.results[0]!.listPValue).toBeCloseTo(20 * t.results[0]!.pValue, 20);
    expect(t.results.slice(1).every((r) => !r.named)).toBe(true);
    // The same evidence under another key, or with no strength, names nobody.
    expect((await traceReport(reading(payload), list, { key: `not ${key}` })).named).toEqual([]);
    expect((await traceReport(reading(payload, 0), list, { key })).named).toEqual([]);
  });

  it('refuses a report without soft evidence, a bad level and an empty list', async () => {
    const { soft: _, ...bare } = reading('0000000000000000');
    void _;
    await expect(traceReport({ ...bare, scheme: 'classic' }, list, { key })).rejects.toMatchObject({
      code: 'INVALID_ARGUMENT',
      message: expect.stringMatching(/no soft evidence/),
    });
    await expect(
      traceReport(reading('0000000000000000'), list, { key, level: 2 }),
    ).rejects.toMatchObject({ code: 'INVALID_ARGUMENT' });
    await expect(traceReport(reading('0000000000000000'), [], { key })).rejects.toMatchObject({
      code: 'INVALID_ARGUMENT',
      message: expect.stringMatching(/empty/),
    });
  });
});

describe('copy file names', () => {
  it('keeps safe characters and replaces the rest', () => {
    expect(safeFileId('alice@example.com')).toBe('alice_example.com');
    expect(safeFileId('../../etc/passwd')).toBe('etc_passwd');
    expect(safeFileId('Ünïcode ñame')).toBe('n_code_ame');
    expect(safeFileId('x'.repeat(100))).toHaveLength(64);
    expect(copyFileName('dir/scene.gltf', 'Bob Smith')).toBe('scene.Bob_Smith.gltf');
    expect(copyFileName('mesh', '...')).toBe('mesh.recipient');
  });
});

describe('progressLine', () => {
  it('draws the phase as a bar, with no escape codes and never wider than the terminal', () => {
    const line = progressLine({ phase: 'spectra', done: 35, total: 70, elapsed: 12.7 }, 80);
    expect(line).toBe(`spectra [${'#'.repeat(15)}${'-'.repeat(15)}] 35/70 · 12 s`);
    for (const columns of [10, 20, 40]) {
      const narrow = progressLine({ phase: 'spectra', done: 1, total: 70, elapsed: 1 }, columns);
      expect(narrow.length).toBeLessThan(columns);
    }
  });

  it('follows the copies in batch mode', () => {
    const line = progressLine(
      { phase: 'mark', done: 0, total: 1, copies: { done: 3, total: 10 }, elapsed: 4 },
      60,
    );
    expect(line).toMatch(/^copies \[#+-+\] 3\/10 · 4 s$/);
    expect(line).not.toMatch(/\x1b/); // eslint-disable-line no-control-regex
  });
});

// The pure parts of batch marking, without the wasm: the recipients CSV reader, the payload rule,
// the recipient match and its p-value, copy file names, and the progress line a terminal shows.

import { createHash } from 'node:crypto';
import { describe, expect, it } from 'vitest';
import { copyFileName, safeFileId } from '../../web/lib/batch.js';
import {
  matchRecipient,
  messagePayload,
  parseRecipients,
  recipientMessage,
  type Recipient,
} from '../../web/lib/recipients.js';
import { progressLine } from '../../web/cli/progress.js';

describe('parseRecipients', () => {
  it('reads quotes, doubled quotes, newlines in quotes, CRLF, a BOM and blank lines', async () => {
    const text =
      '\uFEFFName,ID,Message\r\n\r\n x , alice ,\r\n"a, b","line\nbreak ""q""", o1\r\n\n';
    const list = await parseRecipients(text);
    expect(list.map((r) => [r.id, r.message, r.line])).toEqual([
      ['alice', 'alice', 3],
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
      'id,message\nhex:00000000000000a1,\nz,hex:00000000000000A1\n',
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
  const digest = (id: string): string =>
    `hex:${createHash('sha256').update(id, 'utf8').digest('hex').slice(0, 16)}`;

  it('uses the message when given, else the id when it fits, else a digest of the id', async () => {
    expect(await recipientMessage('long customer id', 'c42')).toBe('c42');
    expect(await recipientMessage('bob')).toBe('bob');
    expect(await recipientMessage('ñandú')).toBe('ñandú'); // 7 UTF-8 bytes
    expect(await recipientMessage('hex:0123456789ABCDEF')).toBe('hex:0123456789ABCDEF');
    expect(await recipientMessage('ñandú-x')).toBe(digest('ñandú-x')); // 9 bytes
    expect(await recipientMessage('hex:0123')).toBe(digest('hex:0123')); // the core would refuse it
    expect(await recipientMessage('x', '')).toBe('x'); // an empty message cell: the id rule
    await expect(recipientMessage('x', 'way too long')).rejects.toMatchObject({
      code: 'INVALID_ARGUMENT',
    });
  });

  it('encodes messages the way the core does', () => {
    expect(messagePayload('buyer42')).toBe('6275796572343200');
    expect(messagePayload('hex:0123456789ABCDEF')).toBe('0123456789abcdef');
    expect(messagePayload('')).toBeUndefined();
    expect(messagePayload('123456789')).toBeUndefined();
  });
});

describe('matchRecipient', () => {
  const list: Recipient[] = ['0000000000000000', '00000000ffffffff', 'ffffffffffffffff'].map(
    (payload, i) => ({ id: `r${i}`, message: `hex:${payload}`, payload, line: i + 2 }),
  );

  it('names an exact match, with the union bound over the recipients', () => {
    const m = matchRecipient('00000000ffffffff', true, list);
    expect(m).toMatchObject({
      recipient: 'r1',
      recipientBitErrors: 0,
      runnerUpBitErrors: 32,
      recipientConclusive: true,
      recipientCount: 3,
    });
    expect(m.recipientPValue).toBeCloseTo(3 * 2 ** -64, 30);
  });

  it('counts bit errors, and the p-value grows with them', () => {
    const m = matchRecipient('00000000fffffff0', true, list); // 4 bits off r1
    expect(m.recipientBitErrors).toBe(4);
    const tail = [1, 64, 2016, 41664, 635376].reduce((a, b) => a + b, 0) / 2 ** 64;
    expect(m.recipientPValue / (3 * tail)).toBeCloseTo(1, 12);
  });

  it('names nobody when the mark is not detected, or the payload is no closer than chance', () => {
    expect(matchRecipient('00000000ffffffff', false, list)).toMatchObject({
      recipient: null,
      closestRecipient: 'r1',
    });
    const far = matchRecipient('0f0f0f0f0f0f0f0f', true, list); // 32 bits from each
    expect(far.recipient).toBeNull();
    expect(far.recipientPValue).toBe(1);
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

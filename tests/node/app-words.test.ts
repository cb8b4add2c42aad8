// The app's wording, which users read instead of p-values: marked file names, chances in
// everyday terms, and verdicts for found, not found and informed checks, for a traced recipients
// list (one leaker, colluders, nobody) and for the owner's mark found despite bit errors.

import { describe, expect, it } from 'vitest';
import type { ExtractReport, RecipientTrace, TraceReport } from '../../web/lib/index.js';
import { chance, fileSize, markedName, verdict } from '../../web/app/words.js';

const report = (over: Partial<ExtractReport>): ExtractReport => ({
  payload: '6275796572343200',
  message: 'buyer42',
  detected: true,
  pValue: 1e-12,
  evidence: 'blind',
  scheme: 'classic',
  carriers: 400,
  erasedBits: 0,
  ...over,
});

describe('markedName', () => {
  it.each([
    ['spot.obj', 'spot.marked.obj'],
    ['my.model.v2.PLY', 'my.model.v2.marked.PLY'],
    ['noext', 'noext.marked'],
    ['.hidden', '.hidden.marked'],
  ])('%s -> %s', (name, marked) => expect(markedName(name)).toBe(marked));
});

describe('fileSize', () => {
  it.each([
    [35, '35 bytes'],
    [330624, '323 KiB'],
    [2408417, '2.3 MiB'],
  ])('%d -> %s', (n, words) => expect(fileSize(n)).toBe(words));
});

describe('chance', () => {
  it.each([
    [0.43, '43 %'],
    [0.01, '1 %'],
    [1 / 4321, '1 in 4,321'],
    [3e-13, '1 in 10^12'],
    [0, 'less than 1 in 10^300'],
  ])('%d -> %s', (p, words) => expect(chance(p)).toBe(words));
});

describe('verdict', () => {
  it('names the message when found', () => {
    const v = verdict(report({}));
    expect(v.found).toBe(true);
    expect(v.headline).toBe('Marked: this model carries the message “buyer42”.');
    expect(v.detail).toContain('1 in 10^12');
  });

  it('says which part of the file the mark was read in', () => {
    const v = verdict(report({ part: 'LOD3spShape' }));
    expect(v.detail).toContain('read in the file’s part “LOD3spShape”');
  });

  it('names the other copies of the mark in the file', () => {
    const copy = {
      part: 'connected piece around (0, 0, 5)',
      payload: '6275796572343300',
      message: 'buyer43',
      pValue: 1e-9,
      log10PValue: -9,
    };
    const v = verdict(
      report({ evidence: 'informed', part: 'connected piece around (4, 0, 0)', copies: [copy] }),
    );
    expect(v.detail).toContain(
      'compared against the original, read in the file’s part “connected piece around (4, 0, 0)”',
    );
    expect(v.detail).toContain(
      'mark in another place too: “connected piece around (0, 0, 5)” (“buyer43”).',
    );
    expect(verdict(report({})).detail).not.toContain('another place');
  });

  it('falls back to the payload when the message is not text', () => {
    expect(verdict(report({ message: null })).headline).toContain('the payload 6275796572343200');
  });

  it('says when the original was used, and suggests it when not found', () => {
    expect(verdict(report({ evidence: 'informed' })).detail).toContain(
      'compared against the original',
    );
    const none = verdict(report({ detected: false, pValue: 0.4 }));
    expect(none.found).toBe(false);
    expect(none.headline).toBe('No mark made with this passphrase was found.');
    expect(none.detail).toContain('40 %');
    expect(none.detail).toContain('add it and try again');
    const informedNone = verdict(report({ detected: false, pValue: 0.4, evidence: 'informed' }));
    expect(informedNone.detail).not.toContain('add it');
  });
});

describe('verdict with a recipients list or an expected message', () => {
  const result = (id: string, named: boolean, pValue: number): RecipientTrace => ({
    id,
    payload: '0123456789abcdef',
    derived: true,
    score: named ? 40 : 2,
    pValue,
    log10PValue: Math.log10(pValue),
    listPValue: Math.min(1, 50 * pValue),
    named,
  });
  const traced = (results: RecipientTrace[]): TraceReport => ({
    evidence: 'informed',
    recipients: 50,
    falseAccusationBound: 1e-6,
    named: results.filter((r) => r.named).map((r) => r.id),
    results,
    warnings: [],
  });

  it('names one leaker, two colluders, or nobody, in plain words', () => {
    const one = verdict({ ...report({}), trace: traced([result('buyer0123', true, 1e-20)]) });
    expect(one).toMatchObject({ found: true, headline: 'This copy was leaked by buyer0123.' });
    expect(one.detail).toContain('1 in 10^20');
    const two = verdict({
      ...report({}),
      trace: traced([result('A', true, 1e-20), result('B', true, 1e-12), result('C', false, 0.2)]),
    });
    expect(two.headline).toBe('Combined copies of A and B.');
    expect(two.detail).not.toContain('C:');
    const none = verdict({
      ...report({ detected: false }),
      trace: traced([result('C', false, 0.2)]),
    });
    expect(none).toMatchObject({
      found: false,
      headline: 'No buyer on the list can be named (no mark made with this passphrase was found).',
    });
    const marked = verdict({ ...report({}), trace: traced([result('C', false, 0.01)]) });
    expect(marked.found).toBe(true);
    expect(marked.headline).toMatch(
      /^No buyer on the list can be named \(the owner's mark is there/,
    );
  });

  it("says the owner's mark is present when messageFound, even with bit errors", () => {
    const v = verdict(
      report({ message: 'bzyer4\u0012', bitErrors: 9, messageFound: true, messagePValue: 1e-9 }),
      'buyer42',
    );
    expect(v.headline).toBe("Marked: the owner's mark “buyer42” is in this model.");
    expect(v.detail).toContain('9 of its 64 bits read wrong');
  });
});

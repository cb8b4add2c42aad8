// Plain words for what the core reports: the verdict of a verification and its figures, how
// unlikely a false alarm is, file sizes, and the name of a marked file. Pure functions, so the
// wording is tested in Node.

import { percent, probability } from '../common/numbers.js';
import type { CheckResult, Verdict } from '../common/report.js';
import { listWords, traceWords } from '../common/tracing.js';

/** "spot.obj" -> "spot.marked.obj"; a name without an extension just gets ".marked". */
export function markedName(name: string): string {
  const dot = name.lastIndexOf('.');
  return dot > 0 ? `${name.slice(0, dot)}.marked${name.slice(dot)}` : `${name}.marked`;
}

/** A file size for people: "35 bytes", "323 KiB", "2.3 MiB". */
export function fileSize(bytes: number): string {
  if (bytes < 1024) return `${bytes} bytes`;
  if (bytes < 1024 * 1024) return `${Math.round(bytes / 1024)} KiB`;
  return `${(bytes / 1024 / 1024).toFixed(1)} MiB`;
}

/** A chance in everyday terms: "12 %", "1 in 4,300", "1 in 10^12". */
export function chance(p: number): string {
  if (!(p > 0)) return 'less than 1 in 10^300';
  if (p >= 0.01) return `${Math.round(p * 100)} %`;
  const odds = 1 / p;
  if (odds < 1e6) return `1 in ${Math.round(odds).toLocaleString('en')}`;
  return `1 in 10^${Math.floor(Math.log10(odds))}`;
}

/**
 * Turns an extraction report into the words the Verify section shows (and its report records):
 * with a recipients list traced, who leaked the copy; with the expected owner text, whether its
 * mark is present (even where its bits could not all be read).
 */
export function verdict(report: CheckResult, expected?: string): Verdict {
  const compared = report.evidence === 'informed' ? ', compared against the original' : '';
  const where = report.part !== undefined ? `, read in the file’s part “${report.part}”` : '';
  const against = compared + where;
  if (report.trace !== undefined) {
    const words = traceWords(report.trace, report.detected, chance);
    return {
      found: words.named || report.detected,
      headline: words.headline,
      detail: words.detail,
    };
  }
  if (
    report.detected &&
    report.messageFound === true &&
    expected !== undefined &&
    expected !== ''
  ) {
    return {
      found: true,
      headline: `Marked: the owner's mark “${expected}” is in this model.`,
      detail:
        `The mark was made with this passphrase${against}` +
        (report.bitErrors === 0
          ? '; every bit of it reads back. '
          : `; ${report.bitErrors} of its 64 bits read wrong, but the mark as a whole is unmistakable. `) +
        `A model without this mark would match it this well with a chance of ${chance(report.messagePValue ?? 1)}.` +
        elsewhere(report, expected),
    };
  }
  if (report.detected) {
    const what =
      report.message !== null ? `the message “${report.message}”` : `the payload ${report.payload}`;
    return {
      found: true,
      headline: `Marked: this model carries ${what}.`,
      detail:
        `The mark was made with this passphrase${against}. ` +
        `An unmarked model would look this marked with a chance of ${chance(report.pValue)}.` +
        elsewhere(report, expected),
    };
  }
  return {
    found: false,
    headline: 'No mark made with this passphrase was found.',
    detail:
      `The model reads like an unmarked one${against}: an unmarked model would look at least ` +
      `this marked with a chance of ${chance(report.pValue)}. ` +
      (report.evidence === 'blind'
        ? 'A different passphrase, or a heavily edited copy, can also give this answer; with the original at hand, add it and try again.'
        : 'A different passphrase can also give this answer.'),
  };
}

/** The sentence on the file's other copies of the mark (none: empty). */
function elsewhere(report: CheckResult, expected?: string): string {
  const copies = report.copies ?? [];
  if (copies.length === 0) return '';
  const each = copies.map((c) => {
    const what =
      c.messageFound === true && expected !== undefined
        ? `“${expected}”`
        : c.message !== null
          ? `“${c.message}”`
          : `payload ${c.payload}`;
    return `“${c.part}” (${what})`;
  });
  const places = copies.length === 1 ? 'another place' : `${copies.length} other places`;
  return ` The file holds this passphrase’s mark in ${places} too: ${each.join(', ')}.`;
}

/** The figures under the verdict, as term/definition pairs. */
export function figures(report: CheckResult, expected: string): [string, string][] {
  const rows: [string, string][] = [
    [
      'Read',
      report.evidence === 'informed'
        ? 'against the original (informed)'
        : 'from the suspect alone (blind)',
    ],
    [
      'Message read',
      report.detected
        ? (report.message ?? `payload ${report.payload}`)
        : `none: the bits read (${report.payload}) are noise`,
    ],
    [
      'Bit errors',
      report.bitErrors !== undefined
        ? `${report.bitErrors} of 64 bits differ from “${expected}”` +
          (report.detected ? '' : ' (a model without the mark gets about 32)')
        : 'enter the expected owner text to count them',
    ],
    [
      'Chance that an unmarked model scores this well',
      `${chance(report.pValue)} (p = ${probability(report.pValue)})`,
    ],
    ['Carriers that voted', `${report.carriers} (bits with no vote: ${report.erasedBits})`],
  ];
  if (report.format !== undefined) rows.splice(1, 0, ['Suspect read as', report.format]);
  const extra = report as { registrationRmsPercent?: number; overlap?: number };
  if (extra.registrationRmsPercent !== undefined) {
    rows.push(['Registration error', `${percent(extra.registrationRmsPercent)} of the diagonal`]);
  }
  if (extra.overlap !== undefined) {
    rows.push(['Overlap with the original', `${Math.round(extra.overlap * 100)} %`]);
  }
  if (report.originalFound !== undefined && report.originalFound < 0.995) {
    rows.push(['Share of the original found', `${Math.round(report.originalFound * 100)} %`]);
  }
  const t = report.trace;
  if (t !== undefined) {
    rows.push([
      'Buyers named',
      t.named.length === 0
        ? `none of the ${t.recipients} on the list`
        : `${listWords(t.named)} (of ${t.recipients} on the list)`,
    ]);
    for (const r of t.results.filter((x) => x.named || x === t.results[0])) {
      rows.push([
        r.named ? `Evidence against ${r.id}` : `Strongest candidate, ${r.id}`,
        `score ${r.score.toPrecision(3)}, chance if innocent ${chance(r.pValue)} ` +
          `(p = ${probability(r.pValue)}; over the list ${probability(r.listPValue)})`,
      ]);
    }
    rows.push([
      'Chance of naming an innocent',
      `at most ${probability(t.falseAccusationBound)} over the whole list`,
    ]);
  }
  return rows;
}

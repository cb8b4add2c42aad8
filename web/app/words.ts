// Plain words for what the core reports: the verdict of a verification, how unlikely a false
// alarm is, file sizes, and the name of a marked file. Pure functions, so the wording is tested in Node.

import type { ExtractReport } from '../lib/index.js';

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

/** The headline and the explanation shown after a verification. */
export interface Verdict {
  found: boolean;
  headline: string;
  detail: string;
}

/** Turns an extraction report into the words the Verify section shows. */
export function verdict(report: ExtractReport): Verdict {
  const against = report.evidence === 'informed' ? ', compared against the original' : '';
  if (report.detected) {
    const what =
      report.message !== null ? `the message “${report.message}”` : `the payload ${report.payload}`;
    return {
      found: true,
      headline: `Marked: this model carries ${what}.`,
      detail:
        `The mark was made with this passphrase${against}. ` +
        `An unmarked model would look this marked with a chance of ${chance(report.pValue)}.`,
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

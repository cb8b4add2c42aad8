// The trace of a recipients list in words, the same for the command line and the app: who leaked
// the copy ("This copy was leaked by buyer0123", "Combined copies of A and B"), or why nobody on
// the list can be named, and the per-recipient rows the verification report tables.

import type { TraceReport } from '../lib/index.js';
import { probability } from './numbers.js';

/** "A", "A and B", "A, B and C". */
export function listWords(ids: readonly string[]): string {
  if (ids.length <= 1) return ids[0] ?? '';
  return `${ids.slice(0, -1).join(', ')} and ${ids[ids.length - 1]}`;
}

/** "50 recipients", "1 recipient". */
export function recipientCount(n: number): string {
  return `${n} recipient${n === 1 ? '' : 's'}`;
}

/**
 * The trace's verdict: a headline naming the buyer(s), or saying no buyer can be named and why,
 * and a sentence or two with the bounds. `detected` is whether a mark under this passphrase was
 * found at all; `chance` words a probability (the app says "1 in 10^12", the CLI "1e-12").
 */
export function traceWords(
  trace: TraceReport,
  detected: boolean,
  chance: (p: number) => string = probability,
): { named: boolean; headline: string; detail: string } {
  const n = recipientCount(trace.recipients);
  const bound = probability(trace.falseAccusationBound);
  const guard =
    `A recipient is named only when the chance that an innocent one scores as high, times the ` +
    `${n} on the list, is at most ${bound}; so the chance that anyone named here is innocent is ` +
    `at most ${bound}, whatever other copies were combined into this one.`;
  const named = trace.results.filter((r) => r.named);
  const each = named
    .map(
      (r) =>
        `${r.id}: an innocent recipient would score this high with a chance of ` +
        `${chance(r.pValue)} (${chance(r.listPValue)} over the list)`,
    )
    .join('; ');
  if (named.length === 1) {
    return {
      named: true,
      headline: `This copy was leaked by ${named[0]!.id}.`,
      detail: `Of the ${n} on the list, only ${named[0]!.id}'s mark is in it. ${each}. ${guard}`,
    };
  }
  if (named.length > 1) {
    return {
      named: true,
      headline: `Combined copies of ${listWords(named.map((r) => r.id))}.`,
      detail:
        `The marks of ${named.length} of the ${n} on the list are in this copy, as when ` +
        `buyers combine their copies before leaking one. ${each}. ${guard}`,
    };
  }
  const best = trace.results[0];
  const why = !detected
    ? 'no mark made with this passphrase was found'
    : `the owner's mark is there, but no recipient's mark passes the ${bound} bound over the ${n}`;
  const strongest =
    best === undefined
      ? ''
      : ` Some innocent on the list would score as high as the strongest candidate, ` +
        `${best.id}, with a chance of up to ${chance(best.listPValue)}.`;
  return {
    named: false,
    headline: `No buyer on the list can be named (${why}).`,
    detail:
      `None of the ${n} is named.${strongest} A copy marked for someone not on this list, ` +
      `with another passphrase, or too damaged also gives this answer. ${guard}`,
  };
}

/** One row per recipient for a report's table: id, score, p-value, list p-value, named. */
export function traceRows(trace: TraceReport): string[][] {
  return trace.results.map((r) => [
    r.id,
    r.score.toPrecision(4),
    String(r.pValue),
    String(r.listPValue),
    r.named ? 'named' : (r.note ?? 'not named'),
  ]);
}

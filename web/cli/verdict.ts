// The verdict of `meshmark extract --report` in words: found or not, under which evidence, how
// unlikely by chance (p-values, as the rest of the command line gives them), the owner's mark when
// --message was given, and, with --recipients, who leaked the copy (web/common/tracing.ts).

import { probability } from '../common/numbers.js';
import type { CheckResult, Verdict } from '../common/report.js';
import { traceWords } from '../common/tracing.js';

/** The verdict of an extraction (and, given recipients, of the trace) in plain words. */
export function verdict(result: CheckResult, expected?: string): Verdict {
  const against = result.evidence === 'informed' ? ', compared against the original' : '';
  const chance = `An unmarked model would look this marked with a chance of ${probability(result.pValue)}.`;
  if (result.trace !== undefined) {
    const words = traceWords(result.trace, result.detected);
    return {
      found: words.named || result.detected,
      headline: words.headline,
      detail: words.detail,
    };
  }
  if (!result.detected) {
    return {
      found: false,
      headline: 'No mark made with this passphrase was found.',
      detail: `The model reads like an unmarked one${against}. ${chance}`,
    };
  }
  if (result.messageFound === true && expected !== undefined) {
    const decoded =
      result.bitErrors === 0
        ? 'every bit reads back'
        : `${result.bitErrors} of its 64 bits read wrong, but the mark as a whole is unmistakable`;
    return {
      found: true,
      headline: `Marked: the owner's mark “${expected}” is in this model.`,
      detail:
        `The mark was made with this passphrase${against}: ${decoded} (a model without this ` +
        `mark scores this well against it with a chance of ${probability(result.messagePValue ?? 1)}).`,
    };
  }
  const what =
    result.message !== null ? `the message “${result.message}”` : `the payload ${result.payload}`;
  return {
    found: true,
    headline: `Marked: this model carries ${what}.`,
    detail: `The mark was made with this passphrase${against} and carries ${what}. ${chance}`,
  };
}

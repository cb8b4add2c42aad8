// The verdict of `meshmark extract --report` in words: found or not, under which evidence, how
// unlikely by chance (p-values, as the rest of the command line gives them), and, with
// --recipients, whose copy it is and how conclusively.

import { probability } from '../common/numbers.js';
import type { CheckResult, Verdict } from '../common/report.js';

/** The verdict of an extraction (and, given recipients, of the match) in plain words. */
export function verdict(result: CheckResult): Verdict {
  const against = result.evidence === 'informed' ? ', compared against the original' : '';
  const chance = `An unmarked model would look this marked with a chance of ${probability(result.pValue)}.`;
  if (!result.detected) {
    const closest =
      result.closestRecipient === undefined || result.closestRecipient === null
        ? ''
        : ` The payload read is no recipient's: the closest, ${result.closestRecipient}, differs in ${result.recipientBitErrors} of 64 bits.`;
    return {
      found: false,
      headline: 'No mark made with this passphrase was found.',
      detail: `The model reads like an unmarked one${against}. ${chance}${closest}`,
    };
  }
  const what =
    result.message !== null ? `the message “${result.message}”` : `the payload ${result.payload}`;
  const base = `The mark was made with this passphrase${against} and carries ${what}. ${chance}`;
  if (result.recipientCount === undefined) {
    return { found: true, headline: `Marked: this model carries ${what}.`, detail: base };
  }
  const of = `${result.recipientCount} recipient${result.recipientCount === 1 ? '' : 's'}`;
  const near =
    `a payload unrelated to all ${of} would come this close to one of them with a chance of ` +
    `${probability(result.recipientPValue ?? 1)}`;
  const next =
    result.runnerUp === null || result.runnerUp === undefined
      ? ''
      : ` The next closest, ${result.runnerUp}, differs in ${result.runnerUpBitErrors} bits.`;
  if (result.recipient !== null && result.recipient !== undefined) {
    return {
      found: true,
      headline: `Marked: this is the copy made for ${result.recipient}.`,
      detail:
        `${base} It differs from ${result.recipient}'s payload in ${result.recipientBitErrors} of ` +
        `64 bits; ${near}.${next}`,
    };
  }
  return {
    found: true,
    headline: `Marked, but not conclusively as any of the ${of}' copies.`,
    detail:
      `${base} The closest recipient, ${result.closestRecipient ?? 'none'}, differs in ` +
      `${result.recipientBitErrors} of 64 bits; ${near}.${next}`,
  };
}

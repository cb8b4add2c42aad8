// Recipients of marked copies: the CSV list a shop keeps (id, optional message), the one rule that
// turns a recipient into the 64-bit payload of their copy, and naming which recipient a suspect's
// payload belongs to, with a p-value that accounts for how many recipients there are.

import { MeshmarkError } from './errors.js';

/** One recipient of a marked copy. */
export interface Recipient {
  /** The recipient's id, as given (cells are trimmed). */
  id: string;
  /** The message embedded in their copy: the `message` column, the id, or `hex:` + a digest. */
  message: string;
  /** The 64-bit payload of their copy, 16 lowercase hex digits. */
  payload: string;
  /** Line of the CSV file the recipient is on (1 = the header), or 0 when not read from a file. */
  line: number;
}

/** Which recipient a suspect's payload belongs to (field names as in the CLI's JSON). */
export interface RecipientMatch {
  /** The recipient whose copy this is, when the match is conclusive; otherwise null. */
  recipient: string | null;
  /** The closest recipient, conclusive or not (null for an empty list). */
  closestRecipient: string | null;
  /** Bits of the payload read that differ from the closest recipient's payload. */
  recipientBitErrors: number;
  /**
   * Chance that a payload unrelated to every recipient comes this close to one of them: the
   * union bound N · P[at most `recipientBitErrors` of 64 fair coin flips differ], at most 1.
   */
  recipientPValue: number;
  /** Whether the mark was detected and `recipientPValue` is below {@link RECIPIENT_P}. */
  recipientConclusive: boolean;
  /** The second closest recipient (null with fewer than two). */
  runnerUp: string | null;
  /** Bits that differ from the runner-up's payload (null with fewer than two recipients). */
  runnerUpBitErrors: number | null;
  /** How many recipients were compared. */
  recipientCount: number;
}

/** A match is conclusive below this p-value: the core's own detection threshold. */
export const RECIPIENT_P = 1e-6;

const encoder = new TextEncoder();

function hex(bytes: Uint8Array): string {
  return [...bytes].map((b) => b.toString(16).padStart(2, '0')).join('');
}

/**
 * The payload a message encodes, as the core reads it (`hex:` + 16 hex digits, or 1 to 8 UTF-8
 * bytes of text, zero-padded), or undefined when the core would refuse the message.
 *
 * @example
 * ```ts
 * messagePayload('buyer42'); // '6275796572343200'
 * messagePayload('hex:00000000000000FF'); // '00000000000000ff'
 * messagePayload('far too long'); // undefined
 * ```
 */
export function messagePayload(message: string): string | undefined {
  if (message.startsWith('hex:')) {
    const digits = message.slice(4);
    return /^[0-9a-fA-F]{16}$/.test(digits) ? digits.toLowerCase() : undefined;
  }
  const bytes = encoder.encode(message);
  if (bytes.length === 0 || bytes.length > 8) return undefined;
  const padded = new Uint8Array(8);
  padded.set(bytes);
  return hex(padded);
}

/**
 * The message embedded in a recipient's copy. The rule, the same when marking and when naming a
 * recipient: `message` when given (it must be a valid message); else the id itself when it is
 * one (at most 8 UTF-8 bytes, or `hex:` + 16 hex digits); else `hex:` + the first 8 bytes of
 * the SHA-256 of the id's UTF-8 bytes.
 *
 * @example
 * ```ts
 * await recipientMessage('bob'); // 'bob'
 * await recipientMessage('alice@example.com'); // 'hex:' + first 16 hex digits of sha256
 * await recipientMessage('order 1234', 'o1234'); // 'o1234'
 * ```
 */
export async function recipientMessage(id: string, message?: string): Promise<string> {
  if (message !== undefined && message !== '') {
    if (messagePayload(message) === undefined) {
      throw new MeshmarkError(
        'INVALID_ARGUMENT',
        `the message '${message}' must be 1 to 8 UTF-8 bytes of text, or hex: and 16 hex digits`,
      );
    }
    return message;
  }
  if (id === '') throw new MeshmarkError('INVALID_ARGUMENT', 'the recipient id is empty');
  if (messagePayload(id) !== undefined) return id;
  const digest = await globalThis.crypto.subtle.digest('SHA-256', encoder.encode(id));
  return `hex:${hex(new Uint8Array(digest, 0, 8))}`;
}

/** Splits CSV text into rows of cells with the line each row starts on (RFC 4180 quoting). */
function csvRows(text: string): { cells: string[]; line: number }[] {
  const rows: { cells: string[]; line: number }[] = [];
  let cells: string[] = [];
  let cell = '';
  let quoted = false; // inside a quoted cell
  let wasQuoted = false; // the current cell had quotes (so it is not trimmed)
  let line = 1;
  let rowLine = 1;
  let quoteLine = 1;
  const endCell = (): void => {
    cells.push(wasQuoted ? cell : cell.trim());
    cell = '';
    wasQuoted = false;
  };
  const endRow = (): void => {
    endCell();
    if (cells.length > 1 || cells[0] !== '') rows.push({ cells, line: rowLine });
    cells = [];
  };
  for (let i = 0; i < text.length; i++) {
    const c = text[i]!;
    if (quoted) {
      if (c === '"' && text[i + 1] === '"') {
        cell += '"';
        i++;
      } else if (c === '"') {
        quoted = false;
      } else {
        if (c === '\n') line++;
        cell += c;
      }
    } else if (c === '"') {
      if (cell.trim() !== '' || wasQuoted) {
        throw new MeshmarkError('PARSE', `line ${line}: a quote inside an unquoted cell`);
      }
      cell = '';
      quoted = true;
      wasQuoted = true;
      quoteLine = line;
    } else if (c === ',') {
      endCell();
    } else if (c === '\n' || c === '\r') {
      if (c === '\r' && text[i + 1] === '\n') i++;
      endRow();
      line++;
      rowLine = line;
    } else if (wasQuoted && c.trim() !== '') {
      throw new MeshmarkError('PARSE', `line ${line}: text after a quoted cell`);
    } else {
      cell += c;
    }
  }
  if (quoted) {
    throw new MeshmarkError('PARSE', `line ${quoteLine}: a quoted cell is never closed`);
  }
  endRow();
  return rows;
}

/**
 * Reads a recipients CSV: a header row with an `id` column and optionally a `message` column
 * (other columns are ignored; names are case-insensitive), then one recipient a row. Cells may
 * be quoted (`"a, b"`, `""` for a quote); unquoted cells are trimmed; CRLF line ends, a UTF-8
 * BOM and blank lines are fine. Each recipient's payload follows {@link recipientMessage}. An
 * empty id, a bad message, a repeated id or two recipients with the same payload throw a
 * `PARSE` {@link MeshmarkError} whose message starts with the line (`line 4: ...`).
 *
 * @example
 * ```ts
 * const recipients = await parseRecipients('id,message\nalice,\nbob,hex:00000000000000b0\n');
 * recipients[1]; // { id: 'bob', message: 'hex:00000000000000b0', payload: '00000000000000b0', line: 3 }
 * ```
 */
export async function parseRecipients(text: string): Promise<Recipient[]> {
  if (typeof text !== 'string') {
    throw new MeshmarkError('INVALID_ARGUMENT', 'the recipients list must be a string');
  }
  const rows = csvRows(text.startsWith('\uFEFF') ? text.slice(1) : text);
  const header = rows.shift();
  if (header === undefined) throw new MeshmarkError('PARSE', 'no header row and no recipients');
  const names = header.cells.map((c) => c.toLowerCase());
  const idColumn = names.indexOf('id');
  const messageColumn = names.indexOf('message');
  if (idColumn < 0) {
    throw new MeshmarkError(
      'PARSE',
      `line ${header.line}: the header row has no 'id' column (it has ${header.cells.map((c) => `'${c}'`).join(', ')})`,
    );
  }
  const byId = new Map<string, number>();
  const byPayload = new Map<string, Recipient>();
  const recipients: Recipient[] = [];
  for (const { cells, line } of rows) {
    const id = cells[idColumn] ?? '';
    const given = messageColumn < 0 ? undefined : cells[messageColumn];
    if (id === '') throw new MeshmarkError('PARSE', `line ${line}: the id is empty`);
    const first = byId.get(id);
    if (first !== undefined) {
      throw new MeshmarkError('PARSE', `line ${line}: the id '${id}' is already on line ${first}`);
    }
    byId.set(id, line);
    let message: string;
    try {
      message = await recipientMessage(id, given);
    } catch (e) {
      throw new MeshmarkError('PARSE', `line ${line}: ${(e as Error).message}`);
    }
    const recipient = { id, message, payload: messagePayload(message)!, line };
    const same = byPayload.get(recipient.payload);
    if (same !== undefined) {
      throw new MeshmarkError(
        'PARSE',
        `line ${line}: '${id}' would get the same payload (${recipient.payload}) as '${same.id}' on line ${same.line}`,
      );
    }
    byPayload.set(recipient.payload, recipient);
    recipients.push(recipient);
  }
  if (recipients.length === 0) throw new MeshmarkError('PARSE', 'no recipients after the header');
  return recipients;
}

function bitErrors(a: string, b: string): number {
  let x = BigInt(`0x${a}`) ^ BigInt(`0x${b}`);
  let n = 0;
  for (; x > 0n; x &= x - 1n) n++;
  return n;
}

/** P[at most `errors` of 64 fair bits differ] = sum_{k <= errors} C(64, k) / 2^64. */
function closeByChance(errors: number): number {
  let term = 2 ** -64; // C(64, 0) / 2^64
  let sum = 0;
  for (let k = 0; k <= errors; k++) {
    sum += term;
    term *= (64 - k) / (k + 1);
  }
  return Math.min(1, sum);
}

/**
 * Compares the payload read from a suspect with every recipient's payload and names the
 * closest. The match is conclusive when the mark was `detected` and the chance that an
 * unrelated payload comes as close to one of the N recipients (union bound over N of the
 * binomial tail) is below {@link RECIPIENT_P}, and no other recipient is as close.
 *
 * @example
 * ```ts
 * const report = await extractFile(bytes, 'suspect.obj', { key });
 * const match = matchRecipient(report.payload, report.detected, recipients);
 * if (match.recipient !== null) console.log(`${match.recipient}'s copy (p = ${match.recipientPValue})`);
 * ```
 */
export function matchRecipient(
  payload: string,
  detected: boolean,
  recipients: readonly Recipient[],
): RecipientMatch {
  if (!/^[0-9a-f]{16}$/.test(payload)) {
    throw new MeshmarkError('INVALID_ARGUMENT', `payload must be 16 lowercase hex digits`);
  }
  const ranked = recipients
    .map((r) => ({ id: r.id, errors: bitErrors(payload, r.payload) }))
    .sort((a, b) => a.errors - b.errors);
  const best = ranked[0];
  const next = ranked[1];
  const errors = best?.errors ?? 64;
  const pValue = Math.min(1, recipients.length * closeByChance(errors));
  const conclusive =
    best !== undefined && detected && pValue < RECIPIENT_P && (next?.errors ?? 65) > errors;
  return {
    recipient: conclusive ? best.id : null,
    closestRecipient: best?.id ?? null,
    recipientBitErrors: errors,
    recipientPValue: pValue,
    recipientConclusive: conclusive,
    runnerUp: next?.id ?? null,
    runnerUpBitErrors: next?.errors ?? null,
    recipientCount: recipients.length,
  };
}

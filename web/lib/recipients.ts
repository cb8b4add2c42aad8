// Recipients of marked copies: the lists a shop keeps (the CSV it marks from, and the manifest a
// batch writes), and the one rule that gives a recipient's copy its message: the payload derived
// from the passphrase and the id (the core's recipientMessage), or the recipient's own message.

import { MeshmarkError } from './errors.js';
import { loadCore, type Core } from './loader.js';

/** One recipient of a marked copy. */
export interface Recipient {
  /** The recipient's id, as given (CSV cells are trimmed). */
  id: string;
  /**
   * The recipient's own message, when their copy carries one instead of the payload derived
   * from the id: the CSV's `message` cell, or a manifest entry from an older batch (whose
   * payloads were the id as text or a digest of it). Undefined: the copy carries the derived
   * payload ({@link recipientMessage}), which tracing tests collusion-safely.
   */
  message?: string;
  /** Line of the CSV file the recipient is on (1 = the header), or 0 when not read from a CSV. */
  line: number;
}

/**
 * How a manifest entry's payload was made: `'derived'` from the passphrase and the id (batches
 * from this version on, unless the CSV gave a message), `'message'` the recipient's own message.
 */
export type PayloadKind = 'derived' | 'message';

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

/** The checked own message of a recipient, or undefined for an empty or missing one. */
export function ownMessage(message: string | undefined): string | undefined {
  if (message === undefined || message === '') return undefined;
  if (messagePayload(message) === undefined) {
    throw new MeshmarkError(
      'INVALID_ARGUMENT',
      `the message '${message}' must be 1 to 8 UTF-8 bytes of text, or hex: and 16 hex digits`,
    );
  }
  return message;
}

/** {@link recipientMessage} on a loaded core (for callers that already hold one). */
export function recipientMessageWith(
  core: Core,
  key: string,
  recipient: string | { id: string; message?: string },
): string {
  const { id, message } = typeof recipient === 'string' ? { id: recipient } : recipient;
  if (typeof key !== 'string') throw new MeshmarkError('INVALID_ARGUMENT', 'key must be a string');
  if (typeof id !== 'string' || id === '') {
    throw new MeshmarkError('INVALID_ARGUMENT', 'the recipient id is empty');
  }
  return ownMessage(message) ?? core.recipientMessage(key, id);
}

/**
 * The message to mark a recipient's copy with, the same rule when marking and when tracing: the
 * recipient's own `message` when given (it must be a valid message), else the payload derived
 * from the passphrase and the id, `hex:` + 16 hex digits (a keyed hash of the id: any two
 * recipients' codewords differ in about half their coded bits, so copies combined by several
 * buyers do not read as a third buyer's, and nobody without the passphrase can compute one).
 *
 * @example
 * ```ts
 * await recipientMessage('shop secret', 'alice@example.com'); // 'hex:' + 16 hex digits
 * await recipientMessage('shop secret', { id: 'order 1234', message: 'o1234' }); // 'o1234'
 * ```
 */
export async function recipientMessage(
  key: string,
  recipient: string | { id: string; message?: string },
): Promise<string> {
  return recipientMessageWith(await loadCore(), key, recipient);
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
 * Reads a recipients list: a CSV, or the manifest (`recipients.json`) a batch wrote, told apart
 * by the text (a manifest is a JSON object). A CSV has a header row with an `id` column and
 * optionally a `message` column (other columns are ignored; names are case-insensitive), then
 * one recipient a row; a non-empty `message` cell is that recipient's own message, otherwise
 * their copy carries the payload derived from the id. Cells may be quoted (`"a, b"`, `""` for a
 * quote); unquoted cells are trimmed; CRLF line ends, a UTF-8 BOM and blank lines are fine. An
 * empty id, a bad message, a repeated id or two own messages with the same payload throw a
 * `PARSE` {@link MeshmarkError} whose message starts with the line (`line 4: ...`). Manifests:
 * see {@link parseManifest} (`options.key` is passed on to it).
 *
 * @example
 * ```ts
 * const recipients = await parseRecipients('id,message\nalice,\nbob,hex:00000000000000b0\n');
 * recipients[0]; // { id: 'alice', line: 2 } (derived payload)
 * recipients[1]; // { id: 'bob', message: 'hex:00000000000000b0', line: 3 }
 * ```
 */
export async function parseRecipients(
  text: string,
  options: { key?: string } = {},
): Promise<Recipient[]> {
  if (typeof text !== 'string') {
    throw new MeshmarkError('INVALID_ARGUMENT', 'the recipients list must be a string');
  }
  const plain = text.startsWith('\uFEFF') ? text.slice(1) : text;
  if (plain.trimStart().startsWith('{')) return parseManifest(plain, options);
  const rows = csvRows(plain);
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
  const list = new RecipientList();
  for (const { cells, line } of rows) {
    const given = messageColumn < 0 ? undefined : cells[messageColumn];
    list.add(cells[idColumn] ?? '', given, line, `line ${line}: `, `on line `);
  }
  if (list.recipients.length === 0) {
    throw new MeshmarkError('PARSE', 'no recipients after the header');
  }
  return list.recipients;
}

/** Recipients gathered one by one, with the checks every list gets. */
class RecipientList {
  readonly recipients: Recipient[] = [];
  readonly #where = new Map<string, string>(); // id -> where it was
  readonly #payloads = new Map<string, { id: string; where: string }>(); // own messages

  add(id: string, given: string | undefined, line: number, at: string, onWhere: string): void {
    const where = at.replace(/: $/, '').replace(/^line /, '');
    if (id === '') throw new MeshmarkError('PARSE', `${at}the id is empty`);
    const first = this.#where.get(id);
    if (first !== undefined) {
      throw new MeshmarkError('PARSE', `${at}the id '${id}' is already ${onWhere}${first}`);
    }
    this.#where.set(id, where);
    let message: string | undefined;
    try {
      message = ownMessage(given);
    } catch (e) {
      throw new MeshmarkError('PARSE', `${at}${(e as Error).message}`);
    }
    if (message !== undefined) {
      const payload = messagePayload(message)!;
      const same = this.#payloads.get(payload);
      if (same !== undefined) {
        throw new MeshmarkError(
          'PARSE',
          `${at}'${id}' would get the same payload (${payload}) as '${same.id}' ${onWhere}${same.where}`,
        );
      }
      this.#payloads.set(payload, { id, where });
    }
    this.recipients.push(message === undefined ? { id, line } : { id, message, line });
  }
}

/** A manifest entry as far as tracing reads it. */
interface ManifestCopy {
  id?: unknown;
  message?: unknown;
  payload?: unknown;
  payloadKind?: unknown;
}

/**
 * Reads the manifest (`recipients.json`) a batch wrote as a recipients list. Each entry of
 * `copies` says how its payload was made in `payloadKind` (written from this version on):
 * `'derived'` gives the recipient by id alone, `'message'` with its own message (`hex:` + the
 * recorded payload). Entries without `payloadKind` come from older batches, whose payloads were
 * the id as text, a digest of it, or a CSV message: they are read as own messages, unless
 * `options.key` is given and the payload is the one derived from the id under it. So copies of
 * old batches are still traced as what they carry (own messages are named only when read
 * exactly: see the trace report's warnings).
 *
 * @example
 * ```ts
 * const list = await parseManifest(await readFile('copies/recipients.json', 'utf8'));
 * ```
 */
export async function parseManifest(
  text: string,
  options: { key?: string } = {},
): Promise<Recipient[]> {
  let manifest: { copies?: unknown };
  try {
    manifest = JSON.parse(text.startsWith('\uFEFF') ? text.slice(1) : text) as { copies?: unknown };
  } catch (e) {
    throw new MeshmarkError('PARSE', `not a batch manifest: ${(e as Error).message}`);
  }
  if (manifest === null || typeof manifest !== 'object' || !Array.isArray(manifest.copies)) {
    throw new MeshmarkError('PARSE', "not a batch manifest: it has no 'copies' list");
  }
  const copies = manifest.copies as ManifestCopy[];
  const key = options.key;
  const core =
    key !== undefined && copies.some((c) => c?.payloadKind === undefined)
      ? await loadCore()
      : undefined;
  const list = new RecipientList();
  for (const [i, c] of copies.entries()) {
    const at = `copies[${i}]: `;
    if (c === null || typeof c !== 'object' || typeof c.id !== 'string') {
      throw new MeshmarkError('PARSE', `${at}an entry without an id`);
    }
    const payload = typeof c.payload === 'string' ? c.payload.toLowerCase() : undefined;
    if (payload === undefined || !/^[0-9a-f]{16}$/.test(payload)) {
      throw new MeshmarkError('PARSE', `${at}'${c.id}' has no payload of 16 hex digits`);
    }
    let kind = c.payloadKind;
    if (kind === undefined) {
      const derived =
        core !== undefined && c.id !== '' ? core.recipientMessage(key!, c.id).slice(4) : undefined;
      kind = derived === payload ? 'derived' : 'message';
    }
    if (kind !== 'derived' && kind !== 'message') {
      throw new MeshmarkError('PARSE', `${at}unknown payloadKind ${JSON.stringify(kind)}`);
    }
    list.add(c.id, kind === 'derived' ? undefined : `hex:${payload}`, 0, at, 'at ');
  }
  if (list.recipients.length === 0)
    throw new MeshmarkError('PARSE', 'the manifest lists no copies');
  return list.recipients;
}

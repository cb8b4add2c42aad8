// The command line's grammar: help texts and option parsing (node:util parseArgs) for the
// `embed` (one copy, or one per recipient), `extract` and `attack` commands. Anything the user
// typed wrong becomes a UsageError.

import { parseArgs } from 'node:util';
import { CliError } from './failure.js';

export const MAIN_HELP = `meshmark: invisible watermarks for 3D meshes, made and checked on this machine

Usage:
  meshmark embed INPUT OUTPUT --key SECRET --message MSG [--strength S] [--scheme NAME] [--json]
  meshmark embed INPUT --key SECRET --recipients CSV --out-dir DIR [--strength S] [--json]
  meshmark extract SUSPECT --key SECRET [--original FILE] [--message MSG | --recipients LIST]
                   [--report FILE] [--scheme NAME] [--json]
  meshmark attack NAME LEVEL INPUT OUTPUT [--seed N] [--json]
  meshmark --help | --version

Meshes: .obj, .ply, .off, .stl, .glb, .gltf, .3mf are read and marked; the output is written
in the input's format. .fbx, .usdz, .usda, .usdc, .usd, .dae, .3ds and .amf are read (as a
suspect or an original) but not marked: mark the model as glTF/GLB, OBJ or 3MF and export that.
A .gltf's external buffers are read from its folder; rewritten ones are written beside
OUTPUT as <OUTPUT stem>.bin.
Run 'meshmark embed --help', 'meshmark extract --help' or 'meshmark attack --help' for details.`;

export const EMBED_HELP = `Usage: meshmark embed INPUT OUTPUT --key SECRET --message MSG [options]
       meshmark embed INPUT --key SECRET --recipients CSV --out-dir DIR [options]

Hides MSG in the geometry of INPUT under the passphrase SECRET and writes OUTPUT (same format).
With --recipients, writes one marked copy per recipient into DIR instead, reading INPUT and
doing its spectral work once: DIR/<INPUT stem>.<id>.<ext> (ids made safe as file names:
letters, digits, . _ - kept, anything else _), plus DIR/recipients.json, the manifest (id,
file, payload and payloadKind, SHA-256 of each file, distortion). All copies are written or
none is.

  --key SECRET      passphrase; the same one is needed to find the mark
  --message MSG     up to 8 bytes of text, or hex: followed by 16 hex digits
  --recipients CSV  a CSV file with a header row naming an 'id' column and optionally a
                    'message' column (quotes, CRLF and a BOM are fine). Each copy's
                    payload is derived from SECRET and the id (a keyed hash: any two
                    buyers' marks differ in about half their bits, so combined
                    copies name their buyers, never a third); a 'message' cell gives
                    that copy its own message instead (payloadKind "message")
  --out-dir DIR     where the copies go (created if missing); needs --recipients
  --strength S      scheme strength (default: the scheme's own)
  --recompress M    re-compress a glTF output: meshopt (lossless on positions) or
                    draco (16-bit positions, weakens the mark); the report says
                    how the mark fared
  --scheme NAME     marking scheme (default: the core's default scheme)
  --json            print the report as one JSON line (capacity, mrmsPercent,
                    hausdorffPercent, seconds, ...; with --recipients: copies,
                    manifest, seconds, ...)
  -h, --help        show this help

On a terminal, long runs show a progress bar on stderr.`;

export const EXTRACT_HELP = `Usage: meshmark extract SUSPECT --key SECRET [options]

Looks for a mark made with SECRET in SUSPECT and says whether it is there.

  --key SECRET      passphrase the mark was made with
  --original FILE   the unmarked original: informed extraction, which survives
                    remeshing, simplification, cropping and a change of pose
  --message MSG     the message expected: tests its mark on what was read
                    (messageFound, messagePValue; found even where bits read
                    wrong) and counts bitErrors
  --recipients LIST the recipients CSV the copies were made from, or the batch's
                    recipients.json manifest: tests every recipient's mark against
                    what was read and names who leaked SUSPECT (several: combined
                    copies), each with a p-value and the bound over the list; a
                    recipient is named only when that bound is at most 1e-6, so the
                    chance of naming any innocent is at most 1e-6
  --report FILE     also write a verification report: SHA-256 of each file, the
                    parameters (never the passphrase), the result, the verdict and a
                    timestamp; JSON, or an HTML page if FILE ends in .html
  --scheme NAME     marking scheme (default: the core's default scheme)
  --json            print the report as one JSON line (payload, message,
                    detected, pValue, bitErrors, messageFound, ...; with
                    --recipients, trace: named, results, falseAccusationBound)
  -h, --help        show this help`;

export const ATTACK_HELP = `Usage: meshmark attack NAME LEVEL INPUT OUTPUT [options]

Applies one attack of the robustness benchmark to INPUT and writes OUTPUT (its extension picks
the format), to test whether a mark survives it. Attacks and their levels:

  reorder             renumber vertices and faces (LEVEL ignored, give 0)
  similarity          random rotation, translation and uniform scale (LEVEL ignored)
  noise A             uniform noise, A in % of the mean distance to the centroid (0.05-0.5)
  smooth N            N iterations of Laplacian smoothing (5-50)
  quantize B          coordinates rounded to B bits over the bounding box (7-11)
  subdivide-midpoint  one midpoint subdivision (LEVEL ignored)
  subdivide-loop      one Loop subdivision (LEVEL ignored)
  simplify P          quadric edge-collapse simplification removing P % of the faces (10-90)
  crop P              cut away P % of the vertices with a random plane (10-50)
  combined            simplify 50 %, crop 30 %, similarity (LEVEL ignored)

  --seed N          seed of the attack's randomness (default 0); same seed, same output
  --json            print the report as one JSON line
  -h, --help        show this help`;

/** A mistake in how the command was called: exit 1, with a pointer to the help. */
export class UsageError extends CliError {
  constructor(message: string, command?: string) {
    super(`${message} (see 'meshmark ${command === undefined ? '' : `${command} `}--help')`, 1);
  }
}

export interface EmbedArgs {
  input: string;
  output: string;
  key: string;
  message: string;
  strength?: number;
  recompress?: 'meshopt' | 'draco';
  scheme?: string;
  json: boolean;
}

export interface BatchArgs {
  input: string;
  key: string;
  recipients: string;
  outDir: string;
  strength?: number;
  scheme?: string;
  json: boolean;
}

export interface AttackArgs {
  attack: string;
  level: number;
  input: string;
  output: string;
  seed: number;
  json: boolean;
}

export interface ExtractArgs {
  suspect: string;
  key: string;
  original?: string;
  message?: string;
  recipients?: string;
  report?: string;
  scheme?: string;
  json: boolean;
}

/** What the user asked for: a command with its arguments, or a help text to print. */
export type Invocation =
  | { kind: 'help'; text: string }
  | { kind: 'version' }
  | { kind: 'embed'; args: EmbedArgs }
  | { kind: 'batch'; args: BatchArgs }
  | { kind: 'extract'; args: ExtractArgs }
  | { kind: 'attack'; args: AttackArgs };

const shared = {
  key: { type: 'string' },
  message: { type: 'string' },
  scheme: { type: 'string' },
  json: { type: 'boolean', default: false },
  help: { type: 'boolean', short: 'h', default: false },
} as const;

/**
 * Parses one command's arguments: the shared options plus `extra`, positionals allowed, unknown
 * options refused. parseArgs's complaints become a UsageError for `command`.
 */
function parseCommand<E extends Record<string, { type: 'string' }>>(
  command: string,
  args: string[],
  extra: E,
) {
  return parseWith(command, args, { ...shared, ...extra });
}

function parseWith<
  O extends Record<
    string,
    { type: 'string' } | { type: 'boolean'; short?: string; default: boolean }
  >,
>(command: string, args: string[], options: O) {
  try {
    return parseArgs({
      args,
      options,
      allowPositionals: true,
      strict: true,
    });
  } catch (e) {
    // parseArgs explains at length; its first sentence names the option and is enough.
    const text = (e instanceof Error ? e.message : String(e)).split('\n')[0] ?? '';
    throw new UsageError(text.replace(/\. To specify a positional.*$/, ''), command);
  }
}

function required(command: string, name: string, value: string | undefined): string {
  if (value === undefined || value === '') throw new UsageError(`--${name} is required`, command);
  return value;
}

function positionals(command: string, got: string[], names: string[]): string[] {
  if (got.length < names.length) {
    throw new UsageError(`missing ${names.slice(got.length).join(' and ')}`, command);
  }
  if (got.length > names.length) {
    throw new UsageError(`unexpected argument '${got[names.length]}'`, command);
  }
  return got;
}

function parseRecompress(text: string | undefined): 'meshopt' | 'draco' | undefined {
  if (text === undefined || text === 'meshopt' || text === 'draco') return text;
  throw new UsageError(`--recompress must be meshopt or draco, got '${text}'`, 'embed');
}

function parseStrength(text: string | undefined): number | undefined {
  if (text === undefined) return undefined;
  const value = Number(text);
  if (text.trim() === '' || !Number.isFinite(value)) {
    throw new UsageError(`--strength must be a number, got '${text}'`, 'embed');
  }
  return value;
}

/** Reads the command line (without `node` and the script path). */
export function parseCommandLine(argv: string[]): Invocation {
  const [command, ...rest] = argv;
  if (command === undefined) throw new UsageError('no command given', undefined);
  if (command === '--help' || command === '-h' || command === 'help') {
    return { kind: 'help', text: MAIN_HELP };
  }
  if (command === '--version' || command === '-V') return { kind: 'version' };
  if (command === 'embed') return parseEmbed(rest);
  if (command === 'extract') {
    const { values, positionals: pos } = parseCommand('extract', rest, {
      original: { type: 'string' },
      recipients: { type: 'string' },
      report: { type: 'string' },
    });
    if (values.help) return { kind: 'help', text: EXTRACT_HELP };
    const [suspect] = positionals('extract', pos, ['SUSPECT']) as [string];
    if (values.recipients !== undefined && values.message !== undefined) {
      throw new UsageError('--recipients and --message exclude each other', 'extract');
    }
    return {
      kind: 'extract',
      args: {
        suspect,
        key: required('extract', 'key', values.key),
        original: values.original,
        message: values.message,
        recipients: nonEmpty('extract', 'recipients', values.recipients),
        report: nonEmpty('extract', 'report', values.report),
        scheme: values.scheme,
        json: values.json,
      },
    };
  }
  if (command === 'attack') return parseAttack(rest);
  throw new UsageError(`unknown command '${command}'`, undefined);
}

function parseEmbed(rest: string[]): Invocation {
  const { values, positionals: pos } = parseCommand('embed', rest, {
    strength: { type: 'string' },
    recompress: { type: 'string' },
    recipients: { type: 'string' },
    'out-dir': { type: 'string' },
  });
  if (values.help) return { kind: 'help', text: EMBED_HELP };
  const recipients = nonEmpty('embed', 'recipients', values.recipients);
  const outDir = nonEmpty('embed', 'out-dir', values['out-dir']);
  if (recipients === undefined) {
    if (outDir !== undefined) throw new UsageError('--out-dir needs --recipients', 'embed');
    const [input, output] = positionals('embed', pos, ['INPUT', 'OUTPUT']) as [string, string];
    return {
      kind: 'embed',
      args: {
        input,
        output,
        key: required('embed', 'key', values.key),
        message: required('embed', 'message', values.message),
        strength: parseStrength(values.strength),
        recompress: parseRecompress(values.recompress),
        scheme: values.scheme,
        json: values.json,
      },
    };
  }
  // Batch mode: one copy per recipient, each with its own message, into --out-dir.
  if (values.message !== undefined) {
    throw new UsageError('--recipients gives each copy its message; drop --message', 'embed');
  }
  if (values.recompress !== undefined) {
    throw new UsageError('--recompress is not available with --recipients', 'embed');
  }
  if (pos.length === 2) {
    throw new UsageError(
      `with --recipients, give --out-dir instead of OUTPUT '${pos[1]}'`,
      'embed',
    );
  }
  const [input] = positionals('embed', pos, ['INPUT']) as [string];
  return {
    kind: 'batch',
    args: {
      input,
      key: required('embed', 'key', values.key),
      recipients,
      outDir: required('embed', 'out-dir', outDir),
      strength: parseStrength(values.strength),
      scheme: values.scheme,
      json: values.json,
    },
  };
}

/** An optional string option that, when given, must not be empty. */
function nonEmpty(command: string, name: string, value: string | undefined): string | undefined {
  if (value === '') throw new UsageError(`--${name} needs a value`, command);
  return value;
}

function parseAttack(rest: string[]): Invocation {
  const { values, positionals: pos } = parseWith('attack', rest, {
    seed: { type: 'string' },
    json: { type: 'boolean', default: false },
    help: { type: 'boolean', short: 'h', default: false },
  });
  if (values.help === true) return { kind: 'help', text: ATTACK_HELP };
  const [attack, levelText, input, output] = positionals('attack', pos, [
    'NAME',
    'LEVEL',
    'INPUT',
    'OUTPUT',
  ]) as [string, string, string, string];
  const level = Number(levelText);
  if (levelText.trim() === '' || !Number.isFinite(level)) {
    throw new UsageError(`LEVEL must be a number, got '${levelText}'`, 'attack');
  }
  const seedText = values.seed;
  const seed = seedText === undefined ? 0 : Number(seedText);
  if (!Number.isSafeInteger(seed) || seed < 0 || seedText?.trim() === '') {
    throw new UsageError(`--seed must be a whole number >= 0, got '${seedText}'`, 'attack');
  }
  return {
    kind: 'attack',
    args: { attack, level, input, output, seed, json: values.json === true },
  };
}

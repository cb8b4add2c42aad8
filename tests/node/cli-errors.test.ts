// How the CLI fails: malformed meshes, missing files and usage mistakes end with exit code 1
// (never a signal), one stderr line naming the file and the problem, and no output left behind.

import { cpSync, existsSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { afterAll, describe, expect, it } from 'vitest';
import { meshmark, runCli, type CliRun } from '../helpers/cli.js';
import { malformedFiles, writeMalformed } from '../helpers/malformed.js';
import { cliPath, fixture, root } from '../helpers/paths.js';

const files = malformedFiles();
const dir = writeMalformed(files);
afterAll(() => rmSync(dir, { recursive: true, force: true }));

/** Exit 1, no signal, exactly one stderr line that starts with `meshmark: `. */
function expectCleanFailure(run: CliRun): string {
  expect(run.signal).toBeNull();
  expect(run.code).toBe(1);
  const lines = run.stderr.trimEnd().split('\n');
  expect(lines).toHaveLength(1);
  expect(lines[0]).toMatch(/^meshmark: /);
  return lines[0] ?? '';
}

describe.each(files)('a mesh with $what ($name)', (bad) => {
  const input = join(dir, bad.name);

  it('embed exits 1 with one line naming the file and the problem, leaving no output', async () => {
    const output = join(dir, `out-${bad.name}`);
    const line = expectCleanFailure(
      await meshmark('embed', input, output, '--key', 'k', '--message', 'hi'),
    );
    expect(line.startsWith(`meshmark: ${input}: `)).toBe(true);
    expect(line).toMatch(bad.mentions);
    expect(existsSync(output)).toBe(false);
    expect(readdirSync(dir).filter((f) => f.includes('out-'))).toEqual([]); // no temp file either
  });

  it('extract exits 1 with one line naming the file', async () => {
    const line = expectCleanFailure(await meshmark('extract', input, '--key', 'k'));
    expect(line.startsWith(`meshmark: ${input}: `)).toBe(true);
    expect(line).toMatch(bad.mentions);
  });
});

describe('files that cannot be read or written', () => {
  it('a missing input is named', async () => {
    const missing = join(dir, 'nope.obj');
    const line = expectCleanFailure(
      await meshmark('embed', missing, join(dir, 'x.obj'), '--key', 'k', '--message', 'm'),
    );
    expect(line).toBe(`meshmark: ${missing}: cannot read: no such file or directory`);
  });

  it('an output in a missing folder is named, and nothing is written', async () => {
    const output = join(dir, 'no-such-folder', 'marked.obj');
    const line = expectCleanFailure(
      await meshmark('embed', fixture('spot.obj'), output, '--key', 'k', '--message', 'm'),
    );
    expect(line).toMatch(
      new RegExp(`^meshmark: ${output.replace(/[.*+?^${}()|[\]\\]/g, '\\$&')}: `),
    );
  });

  it('an output extension that contradicts the input format is refused before any work', async () => {
    const output = join(dir, 'marked.ply');
    const line = expectCleanFailure(
      await meshmark('embed', fixture('spot.obj'), output, '--key', 'k', '--message', 'm'),
    );
    expect(line).toContain('.obj');
    expect(existsSync(output)).toBe(false);
  });
});

describe('options the core refuses', () => {
  it.each([
    ['a strength out of range', ['--message', 'hi', '--strength', '7'], /strength/],
    ['an unknown scheme', ['--message', 'hi', '--scheme', 'nope'], /unknown scheme 'nope'/],
    ['a message too long', ['--message', 'far too long a message'], /message/],
    ['an unknown re-compression', ['--message', 'hi', '--recompress', 'zip'], /--recompress/],
    ['re-compressing an OBJ', ['--message', 'hi', '--recompress', 'meshopt'], /needs a glTF/],
  ])('%s exits 1 with one line about the option, not the file', async (_what, options, message) => {
    const output = join(dir, 'refused.obj');
    const run = await meshmark('embed', fixture('spot.obj'), output, '--key', 'k', ...options);
    const line = expectCleanFailure(run);
    expect(line).toMatch(message);
    expect(line).not.toContain('spot.obj');
    expect(existsSync(output)).toBe(false);
  });
});

describe('a broken installation', () => {
  it('a missing .wasm file is an internal error: exit 2, one line, no crash', async () => {
    const copy = join(dir, 'install');
    cpSync(join(root, 'dist'), copy, { recursive: true, filter: (f) => !f.endsWith('.wasm') });
    writeFileSync(join(copy, 'package.json'), '{"type": "module"}');
    const run = await runCli(join(copy, 'cli', 'main.js'), ['--version']);
    expect(run.code).toBe(2);
    expect(run.stderr.trimEnd().split('\n')).toEqual([
      expect.stringMatching(/^meshmark: internal error: could not load the meshmark wasm module/),
    ]);
  });
});

describe('usage', () => {
  const spot = fixture('spot.obj');
  it.each([
    ['no command', [], /no command/],
    ['an unknown command', ['frob'], /unknown command 'frob'/],
    ['embed without OUTPUT', ['embed', spot, '--key', 'k', '--message', 'm'], /missing OUTPUT/],
    ['embed without --key', ['embed', spot, 'o.obj', '--message', 'm'], /--key is required/],
    ['embed without --message', ['embed', spot, 'o.obj', '--key', 'k'], /--message is required/],
    [
      'a strength that is not a number',
      ['embed', spot, 'o.obj', '--key', 'k', '--message', 'm', '--strength', 'lots'],
      /--strength must be a number/,
    ],
    ['an unknown option', ['extract', spot, '--key', 'k', '--bogus'], /--bogus/],
    ['a second suspect', ['extract', spot, spot, '--key', 'k'], /unexpected argument/],
  ])('%s exits 1 with a pointer to --help', async (_what, args, message) => {
    const run = await meshmark(...args);
    expect(run.code).toBe(1);
    const first = run.stderr.split('\n')[0] ?? '';
    expect(first).toMatch(/^meshmark: /);
    expect(first).toMatch(message);
    expect(first).toMatch(/--help/);
  });

  it.each([
    [['--help'], /meshmark embed INPUT OUTPUT --key SECRET --message MSG/],
    [['embed', '--help'], /--strength S/],
    [['extract', '--help'], /--original FILE/],
  ])('%j prints help and exits 0', async (args, text) => {
    const run = await meshmark(...args);
    expect(run.code).toBe(0);
    expect(run.stdout).toMatch(text);
  });

  it('--version names the core version', async () => {
    const run = await meshmark('--version');
    expect(run.code).toBe(0);
    expect(run.stdout).toMatch(/^meshmark core \d+\.\d+\.\d+/);
  });
});

describe('a reader that closes early', () => {
  it('costs the CLI neither a crash nor its exit code', async () => {
    // `true` exits at once, long before the CLI has its answer: every line hits a closed pipe.
    const { spawnSync } = await import('node:child_process');
    const r = spawnSync(
      'bash',
      [
        '-c',
        `node "$0" extract "$1" --key k --message hi | true; echo "exit \${PIPESTATUS[0]}" >&2`,
        cliPath,
        fixture('cow.obj'),
      ],
      { encoding: 'utf8' },
    );
    expect(r.stderr).not.toMatch(/EPIPE|Error/);
    expect(r.stderr.trim()).toBe('exit 0');
  });
});

#!/usr/bin/env node
// Entry point of the `meshmark` command: parses the command line, runs the command, and is the
// one place that writes errors and sets the exit code (0 ok, 1 bad input or usage, 2 a bug).

import { coreVersion } from '../lib/index.js';
import { runAttack } from './attack.js';
import { runBatch } from './batch.js';
import { runEmbed } from './embed.js';
import { runExtract } from './extract.js';
import { CliError } from './failure.js';
import { MAIN_HELP, parseCommandLine } from './usage.js';

// A reader that closes early (`meshmark extract … | head -1`) is not an error: the rest of the
// output is dropped and the command still finishes, with its own exit code.
let stdoutClosed = false;
process.stdout.on('error', (e: NodeJS.ErrnoException) => {
  if (e.code !== 'EPIPE') throw e;
  stdoutClosed = true;
});

const print = (line: string): void => {
  if (!stdoutClosed) process.stdout.write(`${line}\n`);
};

async function run(argv: string[]): Promise<void> {
  const call = parseCommandLine(argv);
  switch (call.kind) {
    case 'help':
      return print(call.text);
    case 'version':
      return print(`meshmark core ${await coreVersion()}`);
    case 'embed':
      return runEmbed(call.args, print);
    case 'batch':
      return runBatch(call.args, print);
    case 'extract':
      return runExtract(call.args, print);
    case 'attack':
      return runAttack(call.args, print);
  }
}

/** Runs the CLI and returns the exit code; never throws. */
async function main(argv: string[]): Promise<number> {
  try {
    await run(argv);
    return 0;
  } catch (e) {
    const failure =
      e instanceof CliError
        ? e
        : new CliError(`internal error: ${e instanceof Error ? e.message : String(e)}`, 2);
    // One line, so scripts can show it as is.
    process.stderr.write(`meshmark: ${failure.message.replace(/\s*\n\s*/g, ' ')}\n`);
    if (argv.length === 0) process.stderr.write(`${MAIN_HELP}\n`);
    return failure.exitCode;
  }
}

process.exitCode = await main(process.argv.slice(2));

// Runs the built `meshmark` CLI as a user would (a separate node process) and reads its output:
// exit code, signal, stdout, stderr, and the last stdout line parsed as JSON.

import { spawn } from 'node:child_process';
import { cliPath } from './paths.js';

export interface CliRun {
  code: number | null;
  signal: NodeJS.Signals | null;
  stdout: string;
  stderr: string;
}

/** Runs the built CLI with `args`. */
export function meshmark(...args: string[]): Promise<CliRun> {
  return runCli(cliPath, args);
}

/** Runs the CLI entry point at `cli` (another copy of dist/, say) with `args`. */
export function runCli(cli: string, args: string[]): Promise<CliRun> {
  return new Promise((resolve, reject) => {
    const child = spawn(process.execPath, [cli, ...args], {
      stdio: ['ignore', 'pipe', 'pipe'],
    });
    let stdout = '';
    let stderr = '';
    child.stdout.setEncoding('utf8').on('data', (s: string) => (stdout += s));
    child.stderr.setEncoding('utf8').on('data', (s: string) => (stderr += s));
    child.on('error', reject);
    child.on('close', (code, signal) => resolve({ code, signal, stdout, stderr }));
  });
}

/** The last line of stdout as a JSON object (what --json promises). */
export function lastJson(run: CliRun): Record<string, unknown> {
  const lines = run.stdout.trim().split('\n');
  const last = lines[lines.length - 1] ?? '';
  try {
    return JSON.parse(last) as Record<string, unknown>;
  } catch {
    throw new Error(`stdout's last line is not JSON: ${last}\nstderr: ${run.stderr}`);
  }
}

/** Runs the CLI and fails with its stderr unless it exits 0. */
export async function meshmarkOk(...args: string[]): Promise<CliRun> {
  const run = await meshmark(...args);
  if (run.code !== 0) {
    throw new Error(
      `meshmark ${args.join(' ')} exited ${run.code ?? run.signal}: ${run.stderr.trim()}`,
    );
  }
  return run;
}

/** `meshmark embed INPUT OUTPUT --key KEY --message MESSAGE --json`, its report parsed. */
export async function embedJson(
  input: string,
  output: string,
  key: string,
  message: string,
): Promise<Record<string, unknown>> {
  return lastJson(
    await meshmarkOk('embed', input, output, '--key', key, '--message', message, '--json'),
  );
}

// `npm test`: installs what is missing, builds, then runs every check: the crate's tests,
// clippy, rustfmt and rustdoc (no warnings), the layout rules (scripts/check-layout.mjs), ESLint, Prettier, the TypeScript checks, and Vitest (Node tests and browser
// tests in Chromium). Every check runs even after a failure; any failure makes the exit non-zero.

import { build } from './build.mjs';
import { setup } from './setup.mjs';
import { bin, crateDir, run } from './tools.mjs';

setup({ browser: true });
build();

const checks = [
  ['cargo test', 'cargo', ['test', '--release'], crateDir],
  ['cargo clippy', 'cargo', ['clippy', '--', '-D', 'warnings'], crateDir],
  ['cargo fmt', 'cargo', ['fmt', '--check'], crateDir],
  ['cargo doc', 'cargo', ['doc', '--no-deps', '--lib'], crateDir, { RUSTDOCFLAGS: '-D warnings' }],
  ['check:layout', 'node', ['scripts/check-layout.mjs']],
  ['eslint', bin('eslint'), ['.']],
  ['prettier', bin('prettier'), ['--check', '.']],
  ['tsc (app)', bin('tsc'), ['-p', 'web/app/tsconfig.json']],
  ['tsc (tests)', bin('tsc'), ['-p', 'tests/tsconfig.json']],
  ['tsc (examples)', bin('tsc'), ['-p', 'examples/tsconfig.json']],
  ['vitest', bin('vitest'), ['run']],
];

const failed = [];
for (const [name, cmd, args, cwd, env] of checks) {
  console.log(`\n=== ${name}`);
  if (
    !run(cmd, args, {
      ...(cwd === undefined ? {} : { cwd }),
      ...(env === undefined ? {} : { env }),
    })
  ) {
    failed.push(name);
  }
}
console.log(
  `\nnpm test: ${failed.length === 0 ? 'all checks passed' : `failed: ${failed.join(', ')}`}`,
);
console.log(`${checks.length - failed.length} passed, ${failed.length} failed`);
process.exit(failed.length === 0 ? 0 : 1);

// Where the tests find things: the repository root, the built CLI and app, the fixture meshes
// (in the repository, never outside it), and test-output/ for screenshots.

import { mkdirSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import { join } from 'node:path';

export const root = fileURLToPath(new URL('../..', import.meta.url));
export const cliPath = join(root, 'dist', 'cli', 'main.js');
export const appDir = join(root, 'dist', 'app');

/** A mesh in tests/fixtures/meshes. */
export function fixture(name: string): string {
  return join(root, 'tests', 'fixtures', 'meshes', name);
}

/** test-output/, created on demand (gitignored). */
export function outputDir(): string {
  const dir = join(root, 'test-output');
  mkdirSync(dir, { recursive: true });
  return dir;
}

// Runs one of the core's native benchmark binaries (crate/src/bin) on the shared meshes, or on the
// fixtures when the checkout has no ../shared beside it; mesh paths given on the command line
// replace the default set and every other argument passes through to the binary.

import { existsSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { crateDir, root, run } from './tools.mjs';

const shared = join(root, '..', 'shared', 'meshes');

/**
 * Builds `binary` and runs it on `defaults` (names in the mesh folder, or paths) or the meshes the
 * command line names.
 */
export function runNativeBench(binary, defaults) {
  process.exit(nativeBench(binary, defaults, process.argv.slice(2)) ? 0 : 1);
}

/** {@link runNativeBench} with the arguments given; true when the binary succeeded. */
export function nativeBench(binary, defaults, args) {
  const dir = existsSync(shared) ? shared : join(root, 'tests', 'fixtures', 'meshes');
  const files = args.filter((a) => /\.(obj|ply|off|stl|glb|gltf)$/i.test(a));
  const flags = args.filter((a) => !files.includes(a));
  const meshes = files.length > 0 ? files : defaults.map((m) => resolve(dir, m));
  if (!run('cargo', ['build', '--release', '--bin', binary], { cwd: crateDir })) return false;
  const targetDir = process.env.CARGO_TARGET_DIR ?? join(crateDir, 'target');
  return run(join(targetDir, 'release', binary), [...flags, ...meshes]);
}

// `npm run bench:robustness`: builds the native robustness benchmark and runs it on the shared
// meshes (or the fixtures): every attack of the suite at every level, blind and informed, for the
// robust scheme with the classic scheme's table beside it. Extra arguments pass through
// (e.g. --trials 1, --schemes robust, --attack crop).

import { existsSync } from 'node:fs';
import { join } from 'node:path';
import { crateDir, root, run } from './tools.mjs';

const shared = join(root, '..', 'shared', 'meshes');
const dir = existsSync(shared) ? shared : join(root, 'tests', 'fixtures', 'meshes');
const args = process.argv.slice(2);
const files = args.filter((a) => /\.(obj|ply|off|stl)$/i.test(a));
const flags = args.filter((a) => !files.includes(a));
const meshes =
  files.length > 0
    ? files
    : ['stanford-bunny.obj', 'spot.obj', 'fandisk.obj', 'cow.obj'].map((m) => join(dir, m));

if (!run('cargo', ['build', '--release', '--bin', 'robustness'], { cwd: crateDir }))
  process.exit(1);
const bin = join(crateDir, 'target', 'release', 'robustness');
process.exit(run(bin, [...flags, ...meshes]) ? 0 : 1);

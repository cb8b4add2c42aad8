// `npm run bench:robustness`: every attack of the suite at every level, blind and informed, for
// the robust scheme with the classic scheme's table beside it, on the shared meshes and the
// real-asset set's bench assets (multi-part glTF models: DamagedHelmet, GlassVaseFlowers, the
// Duck, CesiumMilkTruck), then the robust scheme over all of them as one Markdown table (the
// README's). Then the editor cases on the same glTF assets: bench-editors.mjs in a child process
// (it builds dist/ first, marks each asset once with the default scheme and strength, puts it
// through glTF-Transform, gltfpack and Blender, installing them on first use, and reads every
// output back), and its results as a second Markdown table in the summary's style: a row per
// tool case, a column per asset, informed BER with the blind BER in brackets.
//
//   --no-editors   the native attacks only (a quick run)
//   --no-build     the editor cases on dist/ as it is, without building it first
//
// Every other argument passes through to the native binary (e.g. --trials 1, --schemes robust,
// --attack crop, mesh paths); the editor cases take none of them.

import { spawn } from 'node:child_process';
import { join } from 'node:path';
import { createInterface } from 'node:readline';
import { markdown } from './editors/report.mjs';
import { nativeBench } from './native-bench.mjs';
import { root } from './tools.mjs';

const asset = (name) => join(root, 'tests', 'fixtures', 'assets', name);

const MESHES = [
  'stanford-bunny.obj',
  'spot.obj',
  'fandisk.obj',
  'cow.obj',
  'Duck.glb',
  'CesiumMilkTruck.glb',
  asset('DamagedHelmet.glb'),
  asset('GlassVaseFlowers.glb'),
];

const OWN_FLAGS = ['--no-editors', '--no-build'];

/**
 * Runs bench-editors.mjs with `--json`, echoing its output but for the JSON line it ends with;
 * resolves to that line parsed, or null when the child failed or printed none.
 */
function runEditors(noBuild) {
  const args = [join(root, 'scripts', 'bench-editors.mjs'), '--json'];
  if (noBuild) args.push('--no-build');
  console.log(`\n$ node ${args.join(' ')}`);
  return new Promise((resolve) => {
    const child = spawn(process.execPath, args, {
      cwd: root,
      stdio: ['ignore', 'pipe', 'inherit'],
    });
    let result = null;
    createInterface({ input: child.stdout }).on('line', (line) => {
      if (line.startsWith('{"key"')) result = JSON.parse(line);
      else console.log(line);
    });
    child.on('error', (e) => {
      console.error(`could not start the editors bench: ${e.message}`);
      resolve(null);
    });
    child.on('close', (code) => resolve(code === 0 ? result : null));
  });
}

async function main() {
  const started = performance.now();
  const args = process.argv.slice(2);
  if (
    !nativeBench(
      'robustness',
      MESHES,
      args.filter((a) => !OWN_FLAGS.includes(a)),
    )
  )
    return false;
  if (args.includes('--no-editors')) return true;

  const editors = await runEditors(args.includes('--no-build'));
  if (!editors) {
    console.error('failed: the editors bench (scripts/bench-editors.mjs)');
    return false;
  }
  console.log('');
  console.log('Editors, one marked copy per asset (default scheme and strength, message');
  console.log(
    `${editors.message}): informed BER (blind BER) of each tool's output; \\* where bits`,
  );
  console.log("read wrong but the owner's mark was found; — where the case did not run");
  console.log('');
  for (const line of markdown(editors.rows)) console.log(line);
  console.log(`\nbench:robustness in ${((performance.now() - started) / 1000).toFixed(0)} s`);
  return true;
}

process.exit((await main()) ? 0 : 1);

// `npm run bench:editors`: marks each asset of the real-asset set, puts the marked file through
// glTF-Transform, gltfpack and Blender (scripts/editors/), reads every output back blind and
// against the unmarked original, and prints bit errors per tool case and asset.
//
//   npm run bench:editors                    the assets marked "bench" in assets.json
//   npm run bench:editors -- --quick         DamagedHelmet only
//   npm run bench:editors -- --all           every asset of the set
//   npm run bench:editors -- --assets Duck,path/to/model.glb
//   npm run bench:editors -- --tools gltf-transform,gltfpack --case simplify --json --keep

import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, extname, join } from 'node:path';
import { parseArgs } from 'node:util';
import { editorOutputs, TOOLS } from './editors/index.mjs';
import { cell, legend, problems, table } from './editors/report.mjs';
import { mustRun, root } from './tools.mjs';

const KEY = 'bench editors passphrase';
const MESSAGE = 'editor21';

const { values: opts } = parseArgs({
  options: {
    quick: { type: 'boolean', default: false },
    all: { type: 'boolean', default: false },
    assets: { type: 'string' },
    tools: { type: 'string' },
    case: { type: 'string' },
    json: { type: 'boolean', default: false },
    keep: { type: 'boolean', default: false },
    'no-build': { type: 'boolean', default: false },
  },
});

/** The assets to run, from the manifest (by name) or as paths. */
function pickAssets() {
  const manifest = JSON.parse(
    readFileSync(join(root, 'tests', 'fixtures', 'assets', 'assets.json'), 'utf8'),
  );
  const byName = new Map(manifest.assets.map((a) => [a.name, a]));
  const usable = (a) => !a.expect?.error;
  if (opts.assets)
    return opts.assets.split(',').map((n) => byName.get(n) ?? { name: basename(n), file: n });
  if (opts.quick) return [byName.get('DamagedHelmet')];
  return manifest.assets.filter((a) => usable(a) && (opts.all || a.bench));
}

/** Reads a file back, blind and informed; a throw becomes `{ error }`, not an abort. */
async function readBack(extractFile, bytes, name, original) {
  const read = async (options) => {
    try {
      const r = await extractFile(bytes, name, { key: KEY, message: MESSAGE, ...options });
      return {
        bitErrors: r.bitErrors,
        detected: r.detected,
        pValue: r.pValue,
        carriers: r.carriers,
      };
    } catch (e) {
      return { error: `${e.code ?? ''} ${e.message}`.trim() };
    }
  };
  const start = performance.now();
  const blind = await read({});
  const informed = await read({ original });
  return { blind, informed, readSeconds: (performance.now() - start) / 1000 };
}

async function main() {
  if (!opts['no-build']) mustRun('node', ['scripts/build.mjs']);
  const { embedFile, extractFile } = await import('../dist/lib/index.js');
  const tools = opts.tools ? opts.tools.split(',') : TOOLS;
  const only = opts.case ? new RegExp(opts.case) : undefined;
  const work = mkdtempSync(join(tmpdir(), 'meshmark-editors-'));
  const rows = [];
  const started = performance.now();
  try {
    for (const asset of pickAssets()) {
      const input = new Uint8Array(readFileSync(join(root, asset.file)));
      const name = basename(asset.file);
      const original = { bytes: input, name };
      const { bytes } = await embedFile(input, name, { key: KEY, message: MESSAGE });
      const dir = join(work, asset.name);
      const marked = join(work, `${asset.name}.marked${extname(name)}`);
      writeFileSync(marked, bytes);
      console.log(`\n${asset.name}: marked (${name}); outputs in ${dir}`);

      const add = (row) => {
        rows.push({ asset: asset.name, ...row });
        console.log(`  ${row.case.padEnd(44)} ${cell(row)}`);
      };
      add({
        tool: 'none',
        case: 'untouched',
        ok: true,
        seconds: 0,
        ...(await readBack(extractFile, bytes, name, original)),
      });
      for await (const out of editorOutputs(marked, { dir, tools, only })) {
        if (out.skipped || !out.ok) add(out);
        else
          add({
            ...out,
            ...(await readBack(extractFile, readFileSync(out.file), basename(out.file), original)),
          });
      }
    }
  } finally {
    if (opts.keep) console.log(`\nkept the outputs in ${work}`);
    else rmSync(work, { recursive: true, force: true });
  }

  console.log(`\nbench:editors, default strength, key and message fixed (${MESSAGE})\n`);
  for (const line of table(rows)) console.log(line);
  console.log('');
  for (const line of legend) console.log(line);
  const trouble = problems(rows);
  if (trouble.length) console.log(`\n${trouble.join('\n')}`);
  console.log(`\n${rows.length} cases in ${((performance.now() - started) / 1000).toFixed(0)} s`);
  if (opts.json) console.log(JSON.stringify({ key: KEY, message: MESSAGE, rows }));
}

await main();

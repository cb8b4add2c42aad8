// `npm run bench:scenes`: a marked model inside bigger files, read blind and against the original.
//
// 1. OBJ scenes (crate/src/bin/scenes.rs): fandisk among the other meshes, as its own object or
//    joined to them in one, untouched and under similarity, noise 0.1 % and simplification 50 %
//    of the whole scene, then false finds over the same scenes without the mark.
// 2. glTF merges, in Node through the built library: the Duck marked, merged with one and with
//    four other assets by `gltf-transform merge --merge-scenes`, then moved as a whole, joined
//    into one primitive, and simplified to half by `gltf-transform simplify`.
// 3. A scene of about a million vertices holding the 35,947-vertex bunny, marked: seconds of
//    the informed read in Node (median of 3), the model as its own object and joined in one.
//
//   npm run bench:scenes                       all three
//   npm run bench:scenes -- --only gltf,million  some of them (obj, gltf, million)
//   npm run bench:scenes -- --trials 2 --false-keys 32   passed to the OBJ scenes

import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { Logger, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { clearNodeTransform, flatten, joinPrimitives } from '@gltf-transform/functions';
import { nativeBench } from './native-bench.mjs';
import { parseObj, readObj, subdivide } from './subdivide.mjs';
import { bin, mustRun, root } from './tools.mjs';

const KEY = 'bench scenes passphrase';
const MESSAGE = 'owner022';

const args = process.argv.slice(2);
const onlyAt = args.indexOf('--only');
const only = onlyAt >= 0 ? args[onlyAt + 1].split(',') : ['obj', 'gltf', 'million'];
const nativeArgs = onlyAt >= 0 ? args.filter((_, i) => i !== onlyAt && i !== onlyAt + 1) : args;

const fixture = (...p) => join(root, 'tests', 'fixtures', ...p);

/** Reads a suspect blind and informed; the cell of each, and the seconds of both. */
async function readBoth(extractFile, bytes, name, original) {
  const cell = async (options) => {
    try {
      const r = await extractFile(bytes, name, { key: KEY, message: MESSAGE, ...options });
      return { found: r.messageFound === true, bitErrors: r.bitErrors, part: r.part };
    } catch (e) {
      return { error: `${e.code ?? ''} ${e.message}`.trim() };
    }
  };
  const start = performance.now();
  const blind = await cell({});
  const informed = await cell({ original });
  return { blind, informed, seconds: (performance.now() - start) / 1000 };
}

const show = (c) => (c.error ? 'error' : `${c.found ? 'found' : '-'} ${c.bitErrors ?? '-'}`);

/** The glTF document with every mesh's primitives joined into one primitive of one mesh. */
async function oneMesh(document) {
  await document.transform(flatten());
  const root = document.getRoot();
  for (const node of root.listNodes()) if (node.getMesh()) clearNodeTransform(node);
  const meshes = root.listMeshes();
  const prims = meshes.flatMap((m) => m.listPrimitives());
  // One material for all, as a kit-bash joined in an editor ends up with: joinPrimitives
  // joins only primitives that share one, and the same attributes: positions are what count.
  for (const p of prims) {
    p.setMaterial(prims[0].getMaterial());
    for (const semantic of p.listSemantics())
      if (semantic !== 'POSITION') p.setAttribute(semantic, null);
    for (const target of p.listTargets()) p.removeTarget(target);
  }
  const joined = joinPrimitives(prims);
  for (const m of meshes.slice(1)) m.dispose();
  for (const p of meshes[0].listPrimitives()) meshes[0].removePrimitive(p);
  meshes[0].addPrimitive(joined);
  for (const p of prims) p.dispose();
  for (const node of root.listNodes())
    if (!node.getMesh() && node.listChildren().length === 0) node.dispose();
  return document;
}

/** The scene under one parent turned 30° about z, scaled 1.7 and moved. */
function moved(document) {
  const scene = document.getRoot().listScenes()[0];
  const parent = document
    .createNode('moved')
    .setRotation([0, 0, Math.sin(Math.PI / 12), Math.cos(Math.PI / 12)])
    .setScale([1.7, 1.7, 1.7])
    .setTranslation([3, -2, 5]);
  for (const child of scene.listChildren()) parent.addChild(child);
  scene.addChild(parent);
  return document;
}

async function gltfMerges(embedFile, extractFile) {
  const work = mkdtempSync(join(tmpdir(), 'meshmark-scenes-'));
  const gt = bin('gltf-transform');
  const io = new NodeIO().registerExtensions(ALL_EXTENSIONS);
  const read = async (path) => (await io.read(path)).setLogger(new Logger(Logger.Verbosity.ERROR));
  try {
    const duck = readFileSync(fixture('meshes', 'Duck.glb'));
    const original = { bytes: new Uint8Array(duck), name: 'Duck.glb' };
    const { bytes } = await embedFile(new Uint8Array(duck), 'Duck.glb', {
      key: KEY,
      message: MESSAGE,
    });
    const marked = join(work, 'Duck.marked.glb');
    writeFileSync(marked, bytes);
    const sets = {
      'Duck + 1 asset': ['DamagedHelmet'],
      'Duck + 4 assets': [
        'DamagedHelmet',
        'AntiqueCamera',
        'MosquitoInAmber',
        'QuaterniusMechStan',
      ],
    };
    console.log('\nglTF merges: the Duck (2,399 vertices) marked, read blind and informed');
    console.log(
      `${'file'.padEnd(18)} ${'case'.padEnd(22)} ${'blind'.padEnd(10)} ${'informed'.padEnd(10)} sec  part`,
    );
    for (const [label, others] of Object.entries(sets)) {
      const merged = join(work, `${label.replace(/\W+/g, '-')}.glb`);
      const inputs = others.map((a) => fixture('assets', `${a}.glb`));
      execFileSync(gt, ['merge', marked, ...inputs, merged, '--merge-scenes'], { stdio: 'ignore' });
      const simplified = `${merged}.simplified.glb`;
      execFileSync(gt, ['simplify', merged, simplified, '--ratio', '0.5'], { stdio: 'ignore' });
      const cases = [
        ['as merged', async () => readFileSync(merged)],
        ['moved as a whole', async () => io.writeBinary(moved(await read(merged)))],
        ['joined in one mesh', async () => io.writeBinary(await oneMesh(await read(merged)))],
        ['simplified 50 %', async () => readFileSync(simplified)],
      ];
      for (const [name, make] of cases) {
        const suspect = new Uint8Array(await make());
        const r = await readBoth(extractFile, suspect, 'scene.glb', original);
        const part = r.informed.part ?? r.blind.part ?? '';
        console.log(
          `${label.padEnd(18)} ${name.padEnd(22)} ${show(r.blind).padEnd(10)} ${show(r.informed).padEnd(10)} ${r.seconds.toFixed(1).padStart(4)}  ${part}`,
        );
      }
    }
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

/** OBJ text of meshes, an `o` line for each (`[name, {positions, triangles}]`). */
function objText(objects) {
  const lines = [];
  let base = 1;
  for (const [name, m] of objects) {
    lines.push(`o ${name}`);
    for (const p of m.positions) lines.push(`v ${p[0]} ${p[1]} ${p[2]}`);
    for (const t of m.triangles) lines.push(`f ${t[0] + base} ${t[1] + base} ${t[2] + base}`);
    base += m.positions.length;
  }
  return new TextEncoder().encode(`${lines.join('\n')}\n`);
}

/** The box of a mesh's vertices: [min, max]. */
function box(m) {
  const lo = [Infinity, Infinity, Infinity];
  const hi = [-Infinity, -Infinity, -Infinity];
  for (const p of m.positions)
    for (let k = 0; k < 3; k++) {
      lo[k] = Math.min(lo[k], p[k]);
      hi[k] = Math.max(hi[k], p[k]);
    }
  return [lo, hi];
}

async function millionScene(embedFile, extractFile) {
  const bunnyBytes = new Uint8Array(readFileSync(fixture('meshes', 'stanford-bunny.obj')));
  const original = { bytes: bunnyBytes, name: 'stanford-bunny.obj' };
  const { bytes } = await embedFile(bunnyBytes, 'stanford-bunny.obj', {
    key: KEY,
    message: MESSAGE,
  });
  const bunny = parseObj(new TextDecoder().decode(bytes));
  // Spot split 19² ways (1,057,010 vertices), 3 times the bunny's size, beside it.
  const spot = subdivide(readObj(fixture('meshes', 'spot.obj')), 19);
  const [blo, bhi] = box(bunny);
  const [slo, shi] = box(spot);
  const diag = (lo, hi) => Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
  const s = (3 * diag(blo, bhi)) / diag(slo, shi);
  const big = {
    positions: spot.positions.map((p) => [
      (p[0] - slo[0]) * s + bhi[0] + 0.2 * diag(blo, bhi),
      (p[1] - slo[1]) * s + blo[1],
      (p[2] - slo[2]) * s + blo[2],
    ]),
    triangles: spot.triangles,
  };
  const joined = {
    positions: [...bunny.positions, ...big.positions],
    triangles: [
      ...bunny.triangles,
      ...big.triangles.map((t) => t.map((i) => i + bunny.positions.length)),
    ],
  };
  const vertices = joined.positions.length;
  console.log(
    `\nA ${vertices.toLocaleString('en')}-vertex scene holding the bunny (35,947 vertices), marked`,
  );
  console.log(`${'scene'.padEnd(26)} ${'informed'.padEnd(10)} ${'sec (median of 3)'}`);
  const scenes = [
    [
      'two objects',
      objText([
        ['spot', big],
        ['bunny', bunny],
      ]),
    ],
    ['joined in one object', objText([['scene', joined]])],
  ];
  for (const [name, suspect] of scenes) {
    const times = [];
    let last;
    for (let i = 0; i < 3; i++) {
      const start = performance.now();
      last = await extractFile(suspect, 'scene.obj', { key: KEY, message: MESSAGE, original });
      times.push((performance.now() - start) / 1000);
    }
    times.sort((a, b) => a - b);
    const cell = `${last.messageFound ? 'found' : '-'} ${last.bitErrors}`;
    console.log(`${name.padEnd(26)} ${cell.padEnd(10)} ${times[1].toFixed(2)}  ${last.part ?? ''}`);
  }
}

async function main() {
  let ok = true;
  if (only.includes('obj'))
    ok = nativeBench('scenes', ['fandisk.obj', 'cow.obj', 'spot.obj', 'teapot.obj'], nativeArgs);
  if (only.includes('gltf') || only.includes('million')) {
    mustRun('node', ['scripts/build.mjs']);
    const { embedFile, extractFile } = await import('../dist/lib/index.js');
    if (only.includes('gltf')) await gltfMerges(embedFile, extractFile);
    if (only.includes('million')) await millionScene(embedFile, extractFile);
  }
  process.exit(ok ? 0 : 1);
}

await main();

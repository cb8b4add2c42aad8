// `npm run digests`: a fingerprint of what the core computes, for changes that must not change it
// (moving code, removing doubles). Marks every fixture mesh with fixed keys and messages, attacks
// and reads them back, and prints one SHA-256 per output (marked files, attacked files, reports
// without their timings). Run it before and after a change and compare the two listings.
//
//   npm run digests                 # builds, then prints the listing
//   npm run digests -- --no-build   # uses the current dist/

import { createHash } from 'node:crypto';
import { readdirSync, readFileSync } from 'node:fs';
import { extname, join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { build } from './build.mjs';
import { root } from './tools.mjs';

if (!process.argv.includes('--no-build')) build();
const lib = await import(pathToFileURL(join(root, 'dist/lib/index.js')).href);

const sha = (bytes) => createHash('sha256').update(bytes).digest('hex');
/** A report's digest: every field but the ones that time the run. */
const reportSha = (report) =>
  sha(JSON.stringify(report, (k, v) => (/seconds$/i.test(k) ? undefined : v)));

const folders = ['tests/fixtures/meshes', 'tests/fixtures/formats', 'tests/fixtures/gltf'];
const meshExt = new Set(['.obj', '.ply', '.off', '.stl', '.glb', '.gltf']);
const files = folders.flatMap((f) =>
  readdirSync(join(root, f))
    .filter((n) => meshExt.has(extname(n).toLowerCase()))
    .sort()
    .map((n) => ({ name: n, bytes: new Uint8Array(readFileSync(join(root, f, n))) })),
);

const key = 'digest passphrase';
const message = 'digest01';
const lines = [];
const record = (what, value) => {
  lines.push(`${value}  ${what}`);
  console.log(`${value}  ${what}`);
};
/** Runs `call`; an error is part of the behaviour too, so its code is the digest. */
async function attempt(what, call) {
  try {
    return await call();
  } catch (e) {
    record(what, `error:${e.code ?? e.message}`);
    return undefined;
  }
}

for (const { name, bytes } of files) {
  for (const scheme of ['robust', 'classic']) {
    if (scheme === 'classic' && bytes.length > 2_000_000) continue;
    const tag = `${name} ${scheme}`;
    const marked = await attempt(`${tag} embed`, () =>
      lib.embedFile(bytes, name, { key, message, scheme }),
    );
    if (marked === undefined) continue;
    record(`${tag} embed file`, sha(marked.bytes));
    record(`${tag} embed report`, reportSha(marked.report));
    const blind = await attempt(`${tag} blind`, () =>
      lib.extractFile(marked.bytes, name, { key, message, scheme }),
    );
    if (blind) record(`${tag} blind report`, reportSha(blind));
    const original = { bytes, name };
    const informed = await attempt(`${tag} informed`, () =>
      lib.extractFile(marked.bytes, name, { key, message, scheme, original }),
    );
    if (informed) record(`${tag} informed report`, reportSha(informed));
    if (scheme !== 'robust') continue;
    for (const [attack, level] of [
      ['noise', 0.3],
      ['smooth', 10],
      ['quantize', 9],
      ['simplify', 50],
      ['crop', 30],
      ['similarity', 0],
      ['subdivide-loop', 0],
    ]) {
      const hit = await attempt(`${tag} ${attack}`, () =>
        lib.attackFile(marked.bytes, name, { attack, level, seed: 1 }),
      );
      if (hit === undefined) continue;
      record(`${tag} ${attack} file`, sha(hit.bytes));
      const read = await attempt(`${tag} ${attack} informed`, () =>
        lib.extractFile(hit.bytes, name, { key, message, original }),
      );
      if (read) record(`${tag} ${attack} informed report`, reportSha(read));
    }
  }
}
console.log(`\nall: ${sha(lines.join('\n'))} (${lines.length} digests)`);

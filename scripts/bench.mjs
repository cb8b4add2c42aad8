// `npm run bench`: times embed and extract in Node wasm on the benchmark meshes (median of N
// runs, each mesh in its own process so peak memory is per mesh), and, when the core has a
// native bench binary (crate/src/bin/bench.rs), the native timings beside them; then the npm
// package's size and the wasm's, raw and gzipped.
//
//   npm run bench [-- --runs N] [-- FILE...]
//   npm run bench -- --profile [FILE...]   time of each phase, Node wasm and native

import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { parseArgs } from 'node:util';
import { gzipSync } from 'node:zlib';
import { build } from './build.mjs';
import { setup } from './setup.mjs';
import { capture, crateDir, root } from './tools.mjs';

const MESHES = ['stanford-bunny.obj', 'spot.obj', 'fandisk.obj', 'cow.obj'];
const KEY = 'meshmark bench';
const MESSAGE = 'hex:0123456789abcdef';

/** The shared mesh collection when this checkout sits beside it, else the repository's copies. */
function meshPath(name) {
  const shared = join(root, '..', 'shared', 'meshes', name);
  return existsSync(shared) ? shared : join(root, 'tests', 'fixtures', 'meshes', name);
}

function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
}

async function timed(runs, work) {
  const times = [];
  let last;
  for (let i = 0; i < runs; i++) {
    const t = performance.now();
    last = await work();
    times.push((performance.now() - t) / 1000);
  }
  return { seconds: median(times), last };
}

/** Child mode: benchmarks one file in this fresh process and prints one JSON line. */
async function benchOne(file, runs) {
  const lib = await import(pathToFileURL(join(root, 'dist', 'lib', 'index.js')).href);
  await lib.ready();
  const bytes = new Uint8Array(readFileSync(file));
  const name = basename(file);
  const embed = await timed(runs, () => lib.embedFile(bytes, name, { key: KEY, message: MESSAGE }));
  const marked = embed.last.bytes;
  const blind = await timed(runs, () => lib.extractFile(marked, name, { key: KEY }));
  const informed = await timed(runs, () =>
    lib.extractFile(marked, name, { key: KEY, original: { bytes, name } }),
  );
  const report = embed.last.report;
  console.log(
    JSON.stringify({
      file: name,
      vertices: report.vertices,
      patches: report.patches,
      embedSeconds: embed.seconds,
      extractSeconds: blind.seconds,
      informedExtractSeconds: informed.seconds,
      detected: blind.last.detected && informed.last.detected,
      peakRssMiB: process.resourceUsage().maxRSS / 1024,
      wasmMiB: lib.wasmMemoryBytes() / 2 ** 20,
    }),
  );
}

/** Child mode with --profile: each phase of one embed, blind and informed read, in Node wasm. */
async function profileOne(file) {
  const wasm = await import(pathToFileURL(join(root, 'dist', 'wasm', 'meshmark.js')).href);
  wasm.initSync({ module: readFileSync(join(root, 'dist', 'wasm', 'meshmark_bg.wasm')) });
  const phases = JSON.parse(wasm.profileFile(new Uint8Array(readFileSync(file)), basename(file)));
  console.log(JSON.stringify({ file: basename(file), profile: phases }));
}

/** Prints the per-phase table of every file: Node wasm seconds and native seconds. */
function printProfiles(results, native) {
  for (const r of results) {
    console.log(
      `\n${r.file}: seconds per phase (one run each; informed reuses the original's spectra)`,
    );
    if (r.error !== undefined) {
      console.log(`  ${r.error}`);
      continue;
    }
    const nat = native.rows.get(r.file)?.profile ?? [];
    const rows = r.profile.map((p, i) => [
      p.operation,
      p.phase,
      fmt(p.seconds, 3),
      fmt(nat[i]?.seconds, 3),
    ]);
    const total = (list, op) =>
      list.filter((p) => p.operation === op).reduce((a, p) => a + p.seconds, 0);
    for (const op of ['embed', 'blind', 'informed']) {
      rows.push([op, 'total', fmt(total(r.profile, op), 3), fmt(total(nat, op), 3)]);
    }
    console.log(table(['operation', 'phase', 'wasm s', 'native s'], rows));
  }
}

// ---- Native timings slot -----------------------------------------------------------------
// The core may add crate/src/bin/bench.rs, run as `cargo run --release --bin bench -- FILES...`,
// printing one JSON line per file with `file` (path or name), `embedSeconds`, `extractSeconds`
// and `informedExtractSeconds`. Lines that are not JSON are ignored.
function nativeTimings(files, runs, profile = false) {
  if (!existsSync(join(crateDir, 'src', 'bin', 'bench.rs'))) {
    return { note: 'native: crate/src/bin/bench.rs not present yet', rows: new Map() };
  }
  const out = capture(
    'cargo',
    [
      'run',
      '--quiet',
      '--release',
      '--bin',
      'bench',
      '--',
      ...(profile ? ['--profile'] : ['--runs', String(runs)]),
      ...files,
    ],
    {
      cwd: crateDir,
    },
  );
  if (out === null) return { note: 'native: cargo run --bin bench failed', rows: new Map() };
  const rows = new Map();
  for (const line of out.split('\n')) {
    try {
      const row = JSON.parse(line);
      if (typeof row.file === 'string') rows.set(basename(row.file), row);
    } catch {
      // not a result line
    }
  }
  return { note: 'native: cargo run --release --bin bench', rows };
}

/** What a consumer downloads: the packed npm package, and the wasm raw and gzipped (as served). */
function sizeLines() {
  const kB = (bytes) => `${(bytes / 1000).toFixed(1)} kB`;
  const lines = [];
  const out = capture('npm', ['pack', '--dry-run', '--json']);
  try {
    const [pack] = JSON.parse(out ?? '');
    lines.push(
      `package: ${pack.filename} ${kB(pack.size)} packed, ${kB(pack.unpackedSize)} unpacked, ` +
        `${pack.files.length} files (npm pack --dry-run)`,
    );
  } catch {
    lines.push('package: npm pack --dry-run --json failed');
  }
  const wasm = readFileSync(join(root, 'dist', 'wasm', 'meshmark_bg.wasm'));
  lines.push(
    `wasm: ${kB(wasm.length)} raw, ${kB(gzipSync(wasm, { level: 9 }).length)} gzipped ` +
      `(dist/wasm/meshmark_bg.wasm, zlib level 9)`,
  );
  return lines;
}

/** The table: a header and a cell function of (Node wasm result, native result) per column. */
const COLUMNS = [
  ['mesh', (r) => r.file],
  ['vertices', (r) => r.vertices ?? '—'],
  ['patches', (r) => r.patches ?? '—'],
  ['embed s', (r) => fmt(r.embedSeconds)],
  ['extract s', (r) => fmt(r.extractSeconds)],
  ['informed s', (r) => fmt(r.informedExtractSeconds)],
  ['peak RSS MiB', (r) => fmt(r.peakRssMiB, 0)],
  ['wasm MiB', (r) => fmt(r.wasmMiB, 0)],
  ['native embed s', (_, n) => fmt(n.embedSeconds)],
  ['native extract s', (_, n) => fmt(n.extractSeconds)],
  ['native informed s', (_, n) => fmt(n.informedExtractSeconds)],
];

function fmt(x, digits = 2) {
  return typeof x === 'number' && Number.isFinite(x) ? x.toFixed(digits) : '—';
}

function table(header, rows) {
  const widths = header.map((h, i) => Math.max(h.length, ...rows.map((r) => String(r[i]).length)));
  const line = (cells) => cells.map((c, i) => String(c).padStart(widths[i])).join('  ');
  return [line(header), line(widths.map((w) => '-'.repeat(w))), ...rows.map(line)].join('\n');
}

async function main() {
  const { values, positionals } = parseArgs({
    options: {
      runs: { type: 'string', default: '3' },
      one: { type: 'string' },
      profile: { type: 'boolean', default: false },
    },
    allowPositionals: true,
  });
  const runs = Number(values.runs);
  if (!Number.isInteger(runs) || runs < 1) throw new Error(`--runs must be a positive integer`);
  if (values.one !== undefined) {
    const work = values.profile ? profileOne(values.one) : benchOne(values.one, runs);
    return work.catch((e) => {
      console.log(
        JSON.stringify({ file: basename(values.one), error: `${e.code ?? e.name}: ${e.message}` }),
      );
    });
  }

  setup();
  build();
  // Absolute, since the native bench runs in crate/.
  const files = (positionals.length > 0 ? positionals : MESHES.map(meshPath)).map((f) =>
    resolve(f),
  );
  const results = [];
  for (const file of files) {
    console.error(`bench: ${basename(file)} (${runs} runs each)…`);
    const child = spawnSync(
      process.execPath,
      [
        process.argv[1],
        '--one',
        file,
        '--runs',
        String(runs),
        ...(values.profile ? ['--profile'] : []),
      ],
      {
        encoding: 'utf8',
        stdio: ['ignore', 'pipe', 'pipe'],
      },
    );
    const last = child.stdout.trim().split('\n').pop() ?? '';
    try {
      results.push(JSON.parse(last));
    } catch {
      results.push({
        file: basename(file),
        error: child.stderr.trim().split('\n').pop() || `exit ${child.status}`,
      });
    }
  }
  const native = nativeTimings(files, runs, values.profile);
  if (values.profile) return printProfiles(results, native);
  const rows = results.map((r) =>
    COLUMNS.map(([, cell]) => cell(r, native.rows.get(r.file) ?? {})),
  );
  console.log(`\nNode ${process.version}, wasm (simd128), median of ${runs} runs; ${native.note}`);
  console.log(
    table(
      COLUMNS.map(([name]) => name),
      rows,
    ),
  );
  console.log(`\n${sizeLines().join('\n')}`);
  const failed = results.filter((r) => r.error !== undefined || r.detected === false);
  for (const r of failed) console.log(`${r.file}: ${r.error ?? 'mark not read back'}`);
  process.exitCode = failed.length === 0 ? 0 : 1;
}

await main();

// `npm run bench`: times embed and extract in Node wasm on the benchmark meshes (median of N
// runs, each mesh in its own process so peak memory is per mesh), and, when the core has a
// native bench binary (crate/src/bin/bench.rs), the native timings beside them; then the npm
// package's size and the wasm's, raw and gzipped.
//
//   npm run bench [-- --runs N] [-- FILE...]
//   npm run bench -- --profile [FILE...]   time of each phase, Node wasm and native
//   npm run bench -- --scale none          skip the scale section (bunny, 250k, 1M at 1 and 4
//                                          workers, 5M and 10M scans at 2, growth exponents,
//                                          classic ratio, batch of 100 copies)
//   npm run bench -- --scale 5m,10m        only those meshes of the scale section

import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import { basename, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { parseArgs } from 'node:util';
import { gzipSync } from 'node:zlib';
import { build } from './build.mjs';
import { setup } from './setup.mjs';
import { capture, crateDir, root } from './tools.mjs';
import { scanMesh, subdividedMesh } from './subdivide.mjs';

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

/**
 * Child mode --scale-one: embed and informed extract through a pool of `workers`, or with
 * `workers` 0 by the library on the calling thread (no pool: one thread, one copy of the bytes).
 */
async function scaleOne(file, workers, runs, scheme) {
  const lib = await import(pathToFileURL(join(root, 'dist', 'lib', 'index.js')).href);
  const bytes = new Uint8Array(readFileSync(file));
  const name = basename(file);
  await lib.ready();
  const pool =
    workers === 0
      ? {
          ready: async () => {},
          embedFile: lib.embedFile,
          extractFile: lib.extractFile,
          terminate: () => {},
        }
      : lib.createMeshmarkWorker({ workers });
  try {
    await pool.ready();
    const opts = { key: KEY, message: MESSAGE, scheme, transfer: false };
    const embed = await timed(runs, () => pool.embedFile(bytes, name, opts));
    const informed = await timed(runs, () =>
      pool.extractFile(embed.last.bytes, name, { ...opts, original: { bytes, name } }),
    );
    console.log(
      JSON.stringify({
        file: name,
        workers,
        scheme: embed.last.report.scheme,
        vertices: embed.last.report.vertices,
        embedSeconds: embed.seconds,
        informedExtractSeconds: informed.seconds,
        detected: informed.last.detected && informed.last.bitErrors === 0,
        peakRssMiB: process.resourceUsage().maxRSS / 1024,
        // On the calling thread the library's own instance; a pool's instances are in workers.
        wasmMiB: workers === 0 ? lib.wasmMemoryBytes() / 2 ** 20 : undefined,
      }),
    );
  } finally {
    pool.terminate();
  }
}

/**
 * Child mode --growth-one: the growth exponent with both meshes in this one process, on the
 * calling thread, after one untimed call of each operation on the small mesh. In the scale
 * section the big mesh's single run is its fresh process's first call, partly in V8's baseline
 * code, and the meshes are timed minutes apart on a host whose speed drifts; here each round
 * times the small mesh (median of 3) and the big one (one run) back to back, and its ratio gives
 * the exponent.
 */
async function growthOne(smallFile, bigFile, rounds) {
  const lib = await import(pathToFileURL(join(root, 'dist', 'lib', 'index.js')).href);
  await lib.ready();
  const load = (file) => ({ bytes: new Uint8Array(readFileSync(file)), name: basename(file) });
  const small = load(smallFile);
  const big = load(bigFile);
  const opts = { key: KEY, message: MESSAGE, transfer: false };
  const embed = (m) => lib.embedFile(m.bytes, m.name, opts);
  const informed = (m, marked) =>
    lib.extractFile(marked, m.name, { ...opts, original: { bytes: m.bytes, name: m.name } });
  const smallMarked = (await embed(small)).bytes;
  await informed(small, smallMarked);
  const out = [];
  let vertices = {};
  for (let r = 0; r < rounds; r++) {
    const se = await timed(3, () => embed(small));
    const be = await timed(1, () => embed(big));
    const si = await timed(3, () => informed(small, se.last.bytes));
    const bi = await timed(1, () => informed(big, be.last.bytes));
    vertices = { small: se.last.report.weldedVertices, big: be.last.report.weldedVertices };
    const ok = [si, bi].every((x) => x.last.detected && x.last.bitErrors === 0);
    out.push({
      smallEmbed: se.seconds,
      bigEmbed: be.seconds,
      smallInformed: si.seconds,
      bigInformed: bi.seconds,
      ok,
    });
  }
  console.log(JSON.stringify({ file: big.name, small: small.name, vertices, rounds: out }));
}

/** Child mode --batch-one: one embed, then `copies` copies from one prepared mesh. */
async function batchOne(file, copies) {
  const lib = await import(pathToFileURL(join(root, 'dist', 'lib', 'index.js')).href);
  await lib.ready();
  const bytes = new Uint8Array(readFileSync(file));
  const name = basename(file);
  let t = performance.now();
  await lib.embedFile(bytes, name, { key: KEY, message: MESSAGE });
  const one = (performance.now() - t) / 1000;
  t = performance.now();
  const prepared = await lib.prepareFile(bytes, name);
  let exact = true;
  try {
    for (let i = 0; i < copies; i++) {
      const message = `buyer${i}`;
      const { report } = prepared.embedFile({ key: KEY, message });
      exact &&= report.payload === lib.messagePayload(message);
    }
  } finally {
    prepared.dispose();
  }
  const many = (performance.now() - t) / 1000;
  console.log(JSON.stringify({ file: name, copies, oneSeconds: one, manySeconds: many, exact }));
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

/** Runs `node bench.mjs ...args` in a fresh process and parses its last stdout line. */
function child(args, label, what = label) {
  console.error(`bench: ${what}…`);
  const r = spawnSync(process.execPath, [process.argv[1], ...args], {
    encoding: 'utf8',
    stdio: ['ignore', 'pipe', 'pipe'],
  });
  try {
    return JSON.parse(r.stdout.trim().split('\n').pop() ?? '');
  } catch {
    return { file: label, error: r.stderr.trim().split('\n').pop() || `exit ${r.status}` };
  }
}

/**
 * The meshes of the scale section: the bunny, Spot split into 81 and 361 triangles each, and
 * scan-sized meshes (the bunny split 144 and 289 ways, with noise), which are marked through a
 * proxy.
 */
const SCALE_MESHES = {
  bunny: () => meshPath('stanford-bunny.obj'),
  '250k': () => subdividedMesh(meshPath('spot.obj'), 9),
  '1m': () => subdividedMesh(meshPath('spot.obj'), 19),
  '5m': () => scanMesh(meshPath('stanford-bunny.obj'), 12),
  '10m': () => scanMesh(meshPath('stanford-bunny.obj'), 17),
};

/** Worker counts per scale mesh: a scan's pool is the machine's two cores. */
const SCALE_WORKERS = { '5m': [0, 2], '10m': [0, 2] };

/**
 * A scan-sized scale mesh in real Chromium, on the page's thread and at two workers: runs the
 * browser scale test with MESHMARK_SCALE=`name` and reads the line it prints per run.
 */
function chromiumScale(name) {
  console.error(`bench: ${name} in Chromium…`);
  const r = spawnSync(
    process.execPath,
    [
      join(root, 'node_modules', 'vitest', 'vitest.mjs'),
      'run',
      '--project',
      'browser',
      'tests/browser/scale.test.ts',
    ],
    {
      cwd: root,
      encoding: 'utf8',
      env: { ...process.env, MESHMARK_SCALE: name, NO_COLOR: '1', FORCE_COLOR: '0' },
      stdio: ['ignore', 'pipe', 'pipe'],
    },
  );
  // Colour codes, should the reporter still write them, would stick to the file name.
  // eslint-disable-next-line no-control-regex
  const stdout = r.stdout.replace(/\x1b\[[0-9;]*m/g, '');
  const runs = [
    ...stdout.matchAll(
      /(\S+) in Chromium at (\d+) workers: embed ([\d.]+) s, informed extract ([\d.]+) s, peak memory (\d+) MiB/g,
    ),
  ].map((m) => ({
    file: m[1],
    workers: Number(m[2]),
    embedSeconds: Number(m[3]),
    informedExtractSeconds: Number(m[4]),
    peakMiB: Number(m[5]),
    detected: true,
  }));
  if (r.status !== 0 || runs.length === 0) {
    const why = `${r.stdout}\n${r.stderr}`
      .trim()
      .split('\n')
      .filter((l) => /Error|FAIL|×/.test(l));
    return [...runs, { file: `${name} in Chromium`, error: why[0] ?? `exit ${r.status}` }];
  }
  return runs;
}

/**
 * Issue 7's figures: embed and informed extract on the calling thread and at 1 and 4 workers
 * (each in its own process, so peak RSS is per configuration; median of at least 5 runs on the
 * bunny, one run on the big meshes), the growth exponent of time with vertex count, the classic
 * dense path on the bunny, and the batch of 100 copies against one.
 */
function scaleSection(names, runs) {
  const rows = [];
  for (const name of names) {
    const file = SCALE_MESHES[name]?.();
    if (file === undefined)
      throw new Error(`--scale: unknown mesh ${name} (${Object.keys(SCALE_MESHES).join(', ')})`);
    for (const workers of SCALE_WORKERS[name] ?? [0, 1, 4]) {
      // At least 5 on the bunny: a fresh process's first call runs mostly in V8's baseline
      // code, so a median of 3 rests on the two others alone.
      const r = name === 'bunny' ? Math.max(runs, 5) : 1;
      const args = ['--scale-one', file, '--workers', String(workers), '--runs', String(r)];
      const what =
        workers === 0 ? `${name} on the calling thread` : `${name} at ${workers} worker(s)`;
      rows.push({ ...child(args, what), runs: r });
    }
  }
  const bunny = meshPath('stanford-bunny.obj');
  const classic = names.includes('bunny')
    ? child(['--scale-one', bunny, '--scheme', 'classic', '--runs', '1'], 'bunny, classic')
    : undefined;
  const batch = names.includes('bunny')
    ? child(['--batch-one', bunny, '--copies', '100'], 'bunny, 100 copies')
    : undefined;
  // The growth exponent is of the meshes decomposed whole: the scans are marked through a proxy.
  const largest = names.filter((n) => n === '250k' || n === '1m').pop();
  const growth =
    names.includes('bunny') && largest !== undefined
      ? child(
          ['--growth-one', `${bunny},${SCALE_MESHES[largest]()}`, '--rounds', '2'],
          `growth ${largest}`,
          `bunny and ${largest} in one process`,
        )
      : undefined;

  const browserRows = names.filter((n) => n === '5m' || n === '10m').flatMap(chromiumScale);

  console.log(
    '\nScale (Node wasm; each configuration in its own process; peak RSS of that process;\n' +
      'workers 0: the library on the calling thread, no pool)',
  );
  console.log(
    table(
      [
        'mesh',
        'vertices',
        'workers',
        'runs',
        'embed s',
        'informed s',
        'peak RSS MiB',
        'RSS bytes/vertex',
        'wasm MiB',
        'read back',
      ],
      rows.map((r) => [
        r.file,
        r.vertices ?? '—',
        r.workers ?? '—',
        r.runs,
        fmt(r.embedSeconds),
        fmt(r.informedExtractSeconds),
        fmt(r.peakRssMiB, 0),
        r.vertices ? fmt((r.peakRssMiB * 2 ** 20) / r.vertices, 0) : '—',
        r.wasmMiB === undefined ? '—' : fmt(r.wasmMiB, 0),
        r.error ?? (r.detected ? 'yes' : 'NO'),
      ]),
    ),
  );
  if (browserRows.length > 0) {
    console.log(
      '\nScans in Chromium (tests/browser/scale.test.ts with MESHMARK_SCALE; one run each; peak\n' +
        'memory: PSS summed over every Chromium process, sampled every 0.2 s, workers included)',
    );
    console.log(
      table(
        ['mesh', 'workers', 'embed s', 'informed s', 'peak MiB', 'read back'],
        browserRows.map((r) => [
          r.file,
          r.workers ?? '—',
          fmt(r.embedSeconds),
          fmt(r.informedExtractSeconds),
          fmt(r.peakMiB, 0),
          r.error ?? (r.detected ? 'yes' : 'NO'),
        ]),
      ),
    );
  }
  // Growth is of the meshes decomposed whole; the scans go through a proxy of a fixed size.
  const single = rows.filter(
    (r) => r.workers === 0 && r.vertices !== undefined && r.vertices <= 1_500_000,
  );
  const small = single[0];
  for (const big of single.slice(1)) {
    const v = big.vertices / small.vertices;
    const exp = (key) => Math.log(big[key] / small[key]) / Math.log(v);
    // What O(V log V) would give over the same range.
    const vlogv = 1 + Math.log(Math.log(big.vertices) / Math.log(small.vertices)) / Math.log(v);
    console.log(
      `growth ${small.file} -> ${big.file} (x${v.toFixed(1)} vertices, calling thread): time ~ V^e with ` +
        `e = ${exp('embedSeconds').toFixed(2)} (embed), ${exp('informedExtractSeconds').toFixed(2)} ` +
        `(informed); O(V log V) would be e = ${vlogv.toFixed(2)}`,
    );
  }
  if (growth !== undefined) {
    if (growth.error !== undefined) {
      console.log(`growth in one process: ${growth.error}`);
    } else {
      const v = growth.vertices.big / growth.vertices.small;
      const e = (key) =>
        growth.rounds
          .map((r) => (Math.log(r[`big${key}`] / r[`small${key}`]) / Math.log(v)).toFixed(2))
          .join(', ');
      const vlogv =
        1 + Math.log(Math.log(growth.vertices.big) / Math.log(growth.vertices.small)) / Math.log(v);
      const secs = (key) => growth.rounds.map((r) => fmt(r[key])).join(', ');
      console.log(
        `growth ${growth.small} -> ${growth.file} in one process (calling thread, warmed up; ` +
          `${growth.rounds.length} rounds, each timing both meshes back to back): e = ${e('Embed')} ` +
          `(embed: ${secs('smallEmbed')} s against ${secs('bigEmbed')} s), ${e('Informed')} ` +
          `(informed: ${secs('smallInformed')} s against ${secs('bigInformed')} s); ` +
          `O(V log V) would be e = ${vlogv.toFixed(2)}` +
          (growth.rounds.every((r) => r.ok) ? '' : ' (MARK NOT READ BACK)'),
      );
    }
  }
  if (classic !== undefined && small !== undefined) {
    console.log(
      `classic (dense bases) on the bunny, 1 worker: embed ${fmt(classic.embedSeconds)} s, ` +
        `informed ${fmt(classic.informedExtractSeconds)} s; robust is ` +
        `${fmt(classic.embedSeconds / small.embedSeconds, 1)}x faster to embed, ` +
        `${fmt(classic.informedExtractSeconds / small.informedExtractSeconds, 1)}x to read`,
    );
  }
  if (batch !== undefined) {
    console.log(
      batch.error ??
        `batch: ${batch.copies} copies of the bunny from one prepared mesh ` +
          `${fmt(batch.manySeconds)} s, one embedFile ${fmt(batch.oneSeconds)} s: ` +
          `${fmt(batch.manySeconds / batch.oneSeconds, 1)}x the time of one copy` +
          (batch.exact ? '' : ' (PAYLOAD MISMATCH)'),
    );
  }
  const growthFailed =
    growth !== undefined && growth.error === undefined && !growth.rounds.every((r) => r.ok)
      ? [{ file: growth.file, detected: false }]
      : [];
  const growthError = growth?.error !== undefined ? [growth] : [];
  return [...rows, ...browserRows, classic, batch, ...growthFailed, ...growthError].filter(
    (r) => r !== undefined,
  );
}

async function main() {
  const { values, positionals } = parseArgs({
    options: {
      runs: { type: 'string', default: '3' },
      one: { type: 'string' },
      profile: { type: 'boolean', default: false },
      scale: { type: 'string', default: 'bunny,250k,1m,5m,10m' },
      'scale-one': { type: 'string' },
      'batch-one': { type: 'string' },
      'growth-one': { type: 'string' },
      rounds: { type: 'string', default: '2' },
      workers: { type: 'string', default: '1' },
      scheme: { type: 'string' },
      copies: { type: 'string', default: '100' },
    },
    allowPositionals: true,
  });
  const runs = Number(values.runs);
  if (!Number.isInteger(runs) || runs < 1) throw new Error(`--runs must be a positive integer`);
  if (values['scale-one'] !== undefined) {
    return scaleOne(values['scale-one'], Number(values.workers), runs, values.scheme);
  }
  if (values['growth-one'] !== undefined) {
    const [smallFile, bigFile] = values['growth-one'].split(',');
    return growthOne(smallFile, bigFile, Number(values.rounds));
  }
  if (values['batch-one'] !== undefined) {
    return batchOne(values['batch-one'], Number(values.copies));
  }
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
    const args = ['--one', file, '--runs', String(runs), ...(values.profile ? ['--profile'] : [])];
    results.push(child(args, basename(file), `${basename(file)} (${runs} runs each)`));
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
  const scale = positionals.length > 0 ? [] : values.scale.split(',').filter((x) => x !== 'none');
  const scaled = scale.length > 0 ? scaleSection(scale, runs) : [];
  console.log(`\n${sizeLines().join('\n')}`);
  const failed = [...results, ...scaled].filter(
    (r) => r.error !== undefined || r.detected === false,
  );
  for (const r of failed) console.log(`${r.file}: ${r.error ?? 'mark not read back'}`);
  process.exitCode = failed.length === 0 ? 0 : 1;
}

await main();

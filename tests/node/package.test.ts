// The npm package as a consumer gets it: `npm pack` of the built repository, installed from the
// tarball into a fresh project in a temp folder. Checks what the tarball ships, its package.json
// fields and imports, its types in a strict consumer, Node (examples/node-batch.mjs, the bin), a
// Vite app built against it and run in Chromium, and the examples/viewer build, so it cannot rot.

import { spawnSync, type SpawnSyncReturns } from 'node:child_process';
import {
  copyFileSync,
  existsSync,
  mkdirSync,
  mkdtempSync,
  readdirSync,
  readFileSync,
  rmSync,
  statSync,
  writeFileSync,
} from 'node:fs';
import { builtinModules } from 'node:module';
import { tmpdir } from 'node:os';
import { basename, dirname, join, relative, resolve } from 'node:path';
import type { Page } from 'playwright-core';
import { createServer, preview, type PreviewServer, type ViteDevServer } from 'vite';
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { foreignRequests, launchChromium, type Browser } from '../helpers/browser.js';
import { fixture, outputDir, root } from '../helpers/paths.js';

const KEY = 'packaging test passphrase';
const nodeModules = join(root, 'node_modules');

interface PackedFile {
  path: string;
  size: number;
  mode: number;
}
interface PackInfo {
  filename: string;
  size: number;
  unpackedSize: number;
  files: PackedFile[];
}

let work: string; // the temp folder: tarball, consumer project, viewer build
let consumer: string; // the consumer project
let installed: string; // consumer/node_modules/meshmark
let pack: PackInfo;
const repoPackage = JSON.parse(readFileSync(join(root, 'package.json'), 'utf8')) as {
  version: string;
  dependencies: Record<string, string>;
};

/**
 * The environment for child npm and node runs: without the npm_* variables that `npm test`
 * exports (npm_config_local_prefix and friends would point a child npm back at this repository).
 */
function cleanEnv(): NodeJS.ProcessEnv {
  return Object.fromEntries(
    Object.entries(process.env).filter(([name]) => !name.toLowerCase().startsWith('npm_')),
  );
}

/** Runs a command to completion; a non-zero exit fails the test with its output. */
function mustRun(cmd: string, args: string[], cwd: string): SpawnSyncReturns<string> {
  const r = spawnSync(cmd, args, { cwd, env: cleanEnv(), encoding: 'utf8', timeout: 150_000 });
  if (r.status !== 0) {
    throw new Error(
      `${[cmd, ...args].join(' ')} (in ${cwd}) exited ${r.status ?? r.signal ?? r.error?.message}\n` +
        `${r.stdout}\n${r.stderr}`,
    );
  }
  return r;
}

/** A tool of this repository's devDependencies, run with this Node (the consumer has none). */
function repoTool(pkg: string, binPath: string): string {
  return join(nodeModules, pkg, binPath);
}

/** The last line of stdout as JSON (the CLI's --json contract). */
function lastJson(stdout: string): Record<string, unknown> {
  return JSON.parse(stdout.trim().split('\n').pop() ?? '') as Record<string, unknown>;
}

/** Every file below `dir`, relative to it, with forward slashes. */
function filesBelow(dir: string): string[] {
  return readdirSync(dir, { recursive: true, withFileTypes: true })
    .filter((entry) => entry.isFile())
    .map((entry) => relative(dir, join(entry.parentPath, entry.name)).replaceAll('\\', '/'));
}

const seconds = (t0: number): string => ((performance.now() - t0) / 1000).toFixed(1);

beforeAll(() => {
  if (!existsSync(join(root, 'dist', 'lib', 'index.js')))
    throw new Error('dist/ is missing: run npm run build first');
  work = mkdtempSync(join(tmpdir(), 'meshmark-package-'));
  let t0 = performance.now();
  const packed = mustRun('npm', ['pack', '--json', '--pack-destination', work], root);
  pack = (JSON.parse(packed.stdout) as PackInfo[])[0]!;
  const packTime = seconds(t0);

  consumer = join(work, 'consumer');
  mkdirSync(join(consumer, 'public'), { recursive: true });
  writeFileSync(
    join(consumer, 'package.json'),
    JSON.stringify({ name: 'meshmark-consumer', private: true, type: 'module' }, null, 2),
  );
  t0 = performance.now();
  // --prefer-offline: the runtime dependencies come from npm's cache, which installing this
  // repository filled; the registry is asked only for what the cache lacks.
  mustRun(
    'npm',
    ['install', join(work, pack.filename), '--no-audit', '--no-fund', '--prefer-offline'],
    consumer,
  );
  installed = join(consumer, 'node_modules', 'meshmark');
  // The consumer's own files: a page and app for Vite, its tsconfig, a model, a Node script.
  for (const file of ['index.html', 'main.ts', 'tsconfig.json']) {
    copyFileSync(join(root, 'tests', 'fixtures', 'consumer', file), join(consumer, file));
  }
  copyFileSync(fixture('cow.obj'), join(consumer, 'cow.obj'));
  copyFileSync(fixture('cow.obj'), join(consumer, 'public', 'cow.obj'));
  copyFileSync(join(root, 'examples', 'node-batch.mjs'), join(consumer, 'node-batch.mjs'));
  console.log(`package test: npm pack ${packTime} s, npm install ${seconds(t0)} s`);
}, 180_000);

afterAll(() => {
  if (work !== undefined) rmSync(work, { recursive: true, force: true });
});

describe('the tarball', () => {
  it('ships the library, CLI, shared wording and wasm, and nothing else', () => {
    const paths = pack.files.map((f) => f.path).sort();
    for (const needed of [
      'package.json',
      'README.md',
      'dist/lib/index.js',
      'dist/lib/index.d.ts',
      'dist/lib/loader.js',
      'dist/cli/main.js',
      'dist/common/messages.js',
      'dist/wasm/meshmark.js',
      'dist/wasm/meshmark.d.ts',
      'dist/wasm/meshmark_bg.wasm',
    ]) {
      expect(paths).toContain(needed);
    }
    const allowed = /^(package\.json|README\.md|LICENSE(\.md)?|dist\/(lib|cli|common|wasm)\/.+)$/;
    expect(paths.filter((path) => !allowed.test(path))).toEqual([]);
    // Declarations, maps (with their sources inline) and JavaScript only: no TypeScript sources.
    expect(paths.filter((path) => /\.ts$/.test(path) && !/\.d\.ts$/.test(path))).toEqual([]);
    // The wasm is ~1.2 MB; three megabytes means something big got in (the app, a mesh, ...).
    expect(pack.unpackedSize).toBeLessThan(3 * 2 ** 20);
    const wasm = pack.files.find((f) => f.path === 'dist/wasm/meshmark_bg.wasm')!;
    expect(wasm.size).toBe(statSync(join(root, 'dist', 'wasm', 'meshmark_bg.wasm')).size);
  });

  it('has the package.json fields bundlers and Node rely on', () => {
    const pkg = JSON.parse(readFileSync(join(installed, 'package.json'), 'utf8')) as {
      type: string;
      sideEffects: boolean;
      main: string;
      types: string;
      bin: Record<string, string>;
      exports: Record<string, { types: string; default: string } | string>;
    };
    expect(pkg.type).toBe('module');
    expect(pkg.sideEffects).toBe(false);
    const main = pkg.exports['.'];
    if (typeof main !== 'object') throw new Error('exports["."] must have conditions');
    // `types` first: TypeScript takes the first condition that matches.
    expect(Object.keys(main)[0]).toBe('types');
    for (const path of [main.types, main.default, pkg.main, pkg.types, pkg.bin.meshmark!]) {
      expect(existsSync(join(installed, path)), path).toBe(true);
    }
    const bin = join(installed, pkg.bin.meshmark!);
    expect(readFileSync(bin, 'utf8').startsWith('#!/usr/bin/env node\n')).toBe(true);
    expect(statSync(bin).mode & 0o111).not.toBe(0);
  });

  it('has every import of its JavaScript and declarations inside the package or its dependencies', () => {
    const declared = new Set(Object.keys(repoPackage.dependencies));
    const builtins = new Set(builtinModules);
    const problems: string[] = [];
    // Group 1: a module specifier; group 2: a URL resolved against the file (an asset, a map).
    const reference =
      /\b(?:from\s*|import\s*\(\s*)['"]([^'"]+)['"]|(?:new URL\(\s*['"]|sourceMappingURL=)([^'"\s]+)/g;
    for (const file of filesBelow(installed).filter((f) => /\.(js|d\.ts)$/.test(f))) {
      const text = readFileSync(join(installed, file), 'utf8');
      const here = dirname(join(installed, file));
      for (const match of text.matchAll(reference)) {
        // Example code in doc comments (`import { readFile } from 'node:fs/promises'`) is prose.
        const line = text.slice(text.lastIndexOf('\n', match.index) + 1, match.index);
        if (/^\s*\*/.test(line)) continue;
        const url = match[2];
        if (url !== undefined) {
          if (!/^[a-z]+:/.test(url) && !existsSync(resolve(here, url)))
            problems.push(`${file}: ${url}`);
          continue;
        }
        const spec = match[1]!;
        if (spec.startsWith('.')) {
          const target = resolve(here, spec);
          // A declaration imports `./x.js` and means `./x.d.ts` beside it.
          const candidates = file.endsWith('.d.ts')
            ? [target, target.replace(/\.js$/, '.d.ts')]
            : [target];
          if (!candidates.some((c) => existsSync(c))) problems.push(`${file}: ${spec}`);
        } else {
          const name = spec.startsWith('@')
            ? spec.split('/').slice(0, 2).join('/')
            : spec.split('/')[0]!;
          const isBuiltin = spec.startsWith('node:') || builtins.has(name);
          // The CLI may use Node's modules; the library and wasm glue must not import them
          // (loader.ts reaches node:fs through process.getBuiltinModule, at run time only).
          if (isBuiltin && !file.startsWith('dist/cli/')) problems.push(`${file}: ${spec}`);
          if (!isBuiltin && !declared.has(name) && !declared.has(`@types/${name}`))
            problems.push(`${file}: ${spec} is not a dependency`);
        }
      }
    }
    expect(problems).toEqual([]);
  });

  it('type-checks in a strict NodeNext consumer, declarations included', () => {
    mustRun(process.execPath, [repoTool('typescript', 'bin/tsc'), '-p', 'tsconfig.json'], consumer);
  });
});

describe('from Node', () => {
  it('examples/node-batch.mjs marks a copy per buyer, and the installed bin reads them back', () => {
    const batch = mustRun(
      process.execPath,
      ['node-batch.mjs', 'cow.obj', 'out', '--key', KEY, 'alice', 'bob'],
      consumer,
    );
    expect(batch.stdout).toMatch(/^alice: .*cow\.alice\.obj/m);
    expect(batch.stdout).toMatch(/^bob: .*cow\.bob\.obj/m);

    const cli = join(consumer, 'node_modules', '.bin', 'meshmark');
    expect(mustRun(cli, ['--version'], consumer).stdout).toContain(repoPackage.version);
    const found = lastJson(
      mustRun(
        cli,
        ['extract', 'out/cow.bob.obj', '--key', KEY, '--original', 'cow.obj', '--json'],
        consumer,
      ).stdout,
    );
    expect(found).toMatchObject({ detected: true, evidence: 'informed' });
    // Each copy names its own buyer: the list the example wrote traces alice's copy to alice.
    const other = lastJson(
      mustRun(
        cli,
        ['extract', 'out/cow.alice.obj', '--key', KEY, '--recipients', 'out/buyers.csv', '--json'],
        consumer,
      ).stdout,
    );
    expect(other).toMatchObject({ detected: true, trace: { named: ['alice'], recipients: 2 } });
  });
});

describe('from a bundler and a browser', () => {
  let browser: Browser;
  const servers: (PreviewServer | ViteDevServer)[] = [];

  beforeAll(async () => {
    browser = await launchChromium();
  });

  afterAll(async () => {
    await browser?.close();
    for (const server of servers) await server.close();
  });

  /** Serves a built folder on 127.0.0.1 and opens it in a new page; page errors are collected. */
  async function open(outDir: string, errors: string[]): Promise<Page> {
    const server = await preview({
      configFile: false,
      root: dirname(outDir),
      logLevel: 'warn',
      build: { outDir: basename(outDir) },
      preview: { host: '127.0.0.1', port: 41790, strictPort: false, open: false },
    });
    servers.push(server);
    return openUrl(server.resolvedUrls?.local[0], errors);
  }

  async function openUrl(url: string | undefined, errors: string[]): Promise<Page> {
    if (url === undefined) throw new Error('vite did not report its address');
    const page = await browser.context.newPage();
    page.on('pageerror', (error) => errors.push(error.message));
    await page.goto(url);
    return page;
  }

  /** `vite build` in `cwd` with the repository's Vite; returns its output (warnings included). */
  function viteBuild(cwd: string, args: string[] = []): string {
    const r = mustRun(process.execPath, [repoTool('vite', 'bin/vite.js'), 'build', ...args], cwd);
    return `${r.stdout}\n${r.stderr}`;
  }

  /** Module specifiers that a built chunk still imports from Node: none may be left. */
  function nodeImports(outDir: string): string[] {
    const found: string[] = [];
    for (const file of filesBelow(outDir).filter((f) => f.endsWith('.js'))) {
      const text = readFileSync(join(outDir, file), 'utf8');
      const imports = /\b(?:from\s*|import\s*\(\s*|require\s*\(\s*)["'`](node:[^"'`]+)["'`]/g;
      for (const match of text.matchAll(imports)) found.push(`${file}: ${match[1]}`);
    }
    return found;
  }

  /** Waits for the consumer page's verdict and checks it: marked, and read back blind. */
  async function expectMarkedAndFound(page: Page): Promise<void> {
    const out = page.locator('#out[data-state]');
    await out.waitFor({ timeout: 90_000 });
    const text = await out.textContent();
    expect(await out.getAttribute('data-state'), text ?? '').toBe('done');
    expect(JSON.parse(text ?? '')).toEqual({
      vertices: 2903,
      changed: true,
      detected: true,
      message: 'buyer42',
      evidence: 'blind',
    });
  }

  it('a Vite app builds with the wasm as an asset and no Node imports, and marks in Chromium', async () => {
    const t0 = performance.now();
    const log = viteBuild(consumer);
    const buildTime = seconds(t0);
    const outDir = join(consumer, 'dist');
    const assets = filesBelow(outDir);
    const wasm = assets.filter((f) => /^assets\/meshmark_bg-[\w-]+\.wasm$/.test(f));
    expect(wasm).toHaveLength(1);
    expect(statSync(join(outDir, wasm[0]!)).size).toBe(
      statSync(join(installed, 'dist', 'wasm', 'meshmark_bg.wasm')).size,
    );
    expect(nodeImports(outDir)).toEqual([]);
    // Vite stubs the node: imports of glTF-Transform's NodeIO and draco3dgltf's Node build (the
    // library uses WebIO and never calls them there) and says so; meshmark's own files must not
    // be among the importers.
    const importers = [
      ...log.matchAll(/externalized for browser compatibility, imported by "([^"]+)"/g),
    ]
      .map((m) => relative(join(consumer, 'node_modules'), m[1]!).split('/')[0]!)
      .filter((pkg) => !['@gltf-transform', 'draco3dgltf'].includes(pkg));
    expect(importers).toEqual([]);

    const errors: string[] = [];
    const t1 = performance.now();
    const page = await open(outDir, errors);
    await expectMarkedAndFound(page);
    expect(browser.requests.some((url) => url.endsWith(wasm[0]!))).toBe(true);
    expect(foreignRequests(browser.requests)).toEqual([]);
    expect(errors).toEqual([]);
    console.log(`package test: consumer vite build ${buildTime} s, in Chromium ${seconds(t1)} s`);
  });

  it('the same app runs under the Vite dev server, dependency pre-bundling and all', async () => {
    // The dev server pre-bundles node_modules/meshmark into .vite/deps; the wasm URL must still
    // lead to the file (it is the case Vite users hit first, with no config of their own).
    const server = await createServer({
      configFile: false,
      root: consumer,
      logLevel: 'warn',
      cacheDir: join(work, 'vite-cache'),
      server: { host: '127.0.0.1', port: 41795, strictPort: false },
    });
    servers.push(server);
    await server.listen();
    const errors: string[] = [];
    const page = await openUrl(server.resolvedUrls?.local[0], errors);
    await expectMarkedAndFound(page);
    expect(browser.requests.some((url) => url.endsWith('/meshmark_bg.wasm'))).toBe(true);
    expect(foreignRequests(browser.requests)).toEqual([]);
    expect(errors).toEqual([]);
  });

  it('examples/viewer builds and marks and verifies its sample in a three.js scene', async () => {
    const outDir = join(work, 'viewer');
    // Built in place: `meshmark` is this package by self-reference, i.e. the dist/ just packed.
    viteBuild(root, ['examples/viewer', '--outDir', outDir, '--emptyOutDir', '--logLevel', 'warn']);
    expect(filesBelow(outDir).some((f) => /^assets\/meshmark_bg-[\w-]+\.wasm$/.test(f))).toBe(true);
    expect(nodeImports(outDir)).toEqual([]);

    const errors: string[] = [];
    const page = await open(outDir, errors);
    await page.locator('body[data-state="loaded"]').waitFor({ timeout: 60_000 });
    await page.locator('#message').fill('viewer1');
    await page.locator('#mark').click();
    await page
      .locator(
        'body[data-state="verified"], body[data-state="not-found"], body[data-state="error"]',
      )
      .waitFor({ timeout: 90_000 });
    const status = (await page.locator('#status').textContent()) ?? '';
    expect(await page.locator('body').getAttribute('data-state'), status).toBe('verified');
    expect(status).toContain('Blind: found "viewer1"');
    expect(status).toContain('Against the original: found "viewer1"');
    expect(await page.locator('#download').getAttribute('download')).toBe('spot.marked.obj');
    await page.screenshot({ path: join(outputDir(), 'example-viewer.png') });
    expect(foreignRequests(browser.requests)).toEqual([]);
    expect(errors).toEqual([]);
  });
});

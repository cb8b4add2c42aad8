// `npm run check:layout`: the layout rules the tree keeps, checked. Every source file opens with
// a comment saying what it owns; no module imports one that imports it back (Rust modules of
// crate/src and TypeScript modules of web/); and each folder imports only the layers below it,
// as LAYERS says. Prints every breach and exits 1 when there is one.

import { existsSync, readdirSync, readFileSync, statSync } from 'node:fs';
import { basename, dirname, join, relative, resolve, sep } from 'node:path';
import { isMain, root } from './tools.mjs';

/**
 * What each stage may use, bottom to top. A Rust module's stage is its first path segment under
 * crate/src (`mesh::weld` is in `mesh`), a TypeScript module's is its folder under web/. A stage
 * may always use itself.
 */
export const LAYERS = {
  rust: {
    error: [],
    numeric: ['error'],
    mesh: ['error', 'numeric'],
    io: ['error', 'numeric', 'mesh'],
    spectral: ['error', 'numeric', 'mesh'],
    schemes: ['error', 'numeric', 'mesh', 'spectral'],
    verify: ['error', 'numeric', 'mesh', 'spectral', 'schemes'],
    attack: ['error', 'numeric', 'mesh', 'io'],
    pipeline: ['error', 'numeric', 'mesh', 'io', 'spectral', 'schemes', 'verify', 'attack'],
    wasm: ['error', 'mesh', 'io', 'spectral', 'schemes', 'attack', 'pipeline'],
  },
  web: {
    wasm: [],
    lib: ['wasm'],
    common: ['lib'],
    cli: ['lib', 'common'],
    app: ['lib', 'common'],
  },
};

/** Files below `dir` (recursively) whose names end in one of `exts`. */
function walk(dir, exts, out = []) {
  if (!existsSync(dir)) return out;
  for (const name of readdirSync(dir).sort()) {
    const path = join(dir, name);
    if (statSync(path).isDirectory()) walk(path, exts, out);
    else if (exts.some((e) => name.endsWith(e))) out.push(path);
  }
  return out;
}

/** Code of a Rust file without comments, string contents and its `#[cfg(test)]` modules. */
function rustCode(text) {
  const lines = text.split('\n');
  const kept = [];
  let skipDepth = -1;
  let depth = 0;
  let pendingTest = false;
  for (const raw of lines) {
    const line = raw.replace(/"(?:[^"\\]|\\.)*"/g, '""').replace(/\/\/.*$/, '');
    if (/#\[cfg\(test\)\]/.test(line)) pendingTest = true;
    const opens = (line.match(/\{/g) ?? []).length;
    const closes = (line.match(/\}/g) ?? []).length;
    if (skipDepth < 0 && pendingTest && /\bmod\s+\w+/.test(line)) {
      pendingTest = false;
      if (opens > 0) skipDepth = depth;
      depth += opens - closes;
      continue;
    }
    if (pendingTest && line.trim() !== '' && !/#\[/.test(line)) pendingTest = false;
    depth += opens - closes;
    if (skipDepth >= 0) {
      if (depth <= skipDepth) skipDepth = -1;
      continue;
    }
    kept.push(line);
  }
  return kept.join('\n');
}

/** The Rust module graph of crate/src: module path → the modules it refers to. */
function rustGraph(src) {
  // Test modules (inline `#[cfg(test)]` ones, see rustCode, and `tests.rs` files) are left out:
  // they are not part of the library, and a stage's tests may check it end to end through the
  // pipeline. The bins are benchmarks on top of everything.
  const files = walk(src, ['.rs']).filter(
    (f) => !relative(src, f).startsWith(`bin${sep}`) && basename(f) !== 'tests.rs',
  );
  const moduleOf = new Map();
  for (const f of files) {
    const rel = relative(src, f).split(sep);
    const last = rel.pop().replace(/\.rs$/, '');
    if (last !== 'mod' && last !== 'lib') rel.push(last);
    moduleOf.set(f, rel.join('::'));
  }
  const modules = new Set(moduleOf.values());
  const deepest = (segments) => {
    for (let n = segments.length; n > 0; n--) {
      const m = segments.slice(0, n).join('::');
      if (modules.has(m)) return m;
    }
    return undefined;
  };
  const graph = new Map();
  for (const [file, mod] of moduleOf) {
    const code = rustCode(readFileSync(file, 'utf8'));
    const deps = new Set();
    const own = mod === '' ? [] : mod.split('::');
    // `use` trees: `use crate::a::{b, c::d}` names a::b and a::c::d.
    for (const m of code.matchAll(
      /\buse\s+((?:crate|super|self)(?:::[\w{}, :*]+|::\{[^;]*\}))\s*;/g,
    )) {
      for (const path of expandUse(m[1])) addPath(path);
    }
    for (const m of code.matchAll(/\b((?:crate|super|self)(?:::\w+)+)/g)) addPath(m[1]);
    function addPath(path) {
      const segs = path.split('::');
      let base;
      if (segs[0] === 'crate') base = [];
      else {
        // A file's `self` is its module; each `super` goes one up (mod.rs is its folder's module).
        base = [...own];
        if (segs[0] === 'self') segs.shift();
        else
          while (segs[0] === 'super') {
            segs.shift();
            base.pop();
          }
      }
      const target = deepest([...base, ...segs.filter((s) => s !== 'crate')]);
      if (target !== undefined && target !== mod && target !== '') deps.add(target);
    }
    graph.set(mod, deps);
  }
  return { graph, files: moduleOf };
}

/** The paths a `use` tree names: `crate::a::{b, c::{d, e}}` → crate::a::b, crate::a::c::d, ... */
function expandUse(tree) {
  const brace = tree.indexOf('{');
  if (brace < 0) return [tree.replace(/::\*$/, '')];
  const prefix = tree.slice(0, brace).replace(/::$/, '');
  const inner = tree.slice(brace + 1, tree.lastIndexOf('}'));
  const parts = [];
  let level = 0;
  let start = 0;
  for (let i = 0; i < inner.length; i++) {
    if (inner[i] === '{') level++;
    else if (inner[i] === '}') level--;
    else if (inner[i] === ',' && level === 0) {
      parts.push(inner.slice(start, i));
      start = i + 1;
    }
  }
  parts.push(inner.slice(start));
  return parts
    .map((p) => p.trim())
    .filter((p) => p !== '')
    .flatMap((p) => (p === 'self' ? [prefix] : expandUse(`${prefix}::${p}`)));
}

/** The TypeScript module graph of web/: file (relative to root) → files it imports. */
function webGraph(web) {
  const files = walk(web, ['.ts']).filter((f) => !f.endsWith('.d.ts'));
  const graph = new Map();
  for (const file of files) {
    const text = readFileSync(file, 'utf8');
    const deps = new Set();
    const specs = [
      ...text.matchAll(/^\s*(?:import|export)\b[^'"`;]*?from\s*['"]([^'"]+)['"]/gm),
      ...text.matchAll(/^\s*import\s*['"]([^'"]+)['"]/gm),
      ...text.matchAll(/\bimport\(\s*['"]([^'"]+)['"]\s*\)/g),
      ...text.matchAll(/new URL\(\s*['"](\.[^'"]+\.ts)['"]/g),
    ];
    for (const [, spec] of specs) {
      if (!spec.startsWith('.')) continue;
      const target = resolve(dirname(file), spec.replace(/\.js$/, '.ts'));
      deps.add(relative(root, target));
    }
    graph.set(relative(root, file), deps);
  }
  return graph;
}

/** Strongly connected components of more than one node, or a node that imports itself. */
function cycles(graph) {
  let index = 0;
  const stack = [];
  const on = new Set();
  const idx = new Map();
  const low = new Map();
  const out = [];
  const visit = (v) => {
    idx.set(v, index);
    low.set(v, index++);
    stack.push(v);
    on.add(v);
    for (const w of graph.get(v) ?? []) {
      if (!graph.has(w)) continue;
      if (!idx.has(w)) {
        visit(w);
        low.set(v, Math.min(low.get(v), low.get(w)));
      } else if (on.has(w)) low.set(v, Math.min(low.get(v), idx.get(w)));
    }
    if (low.get(v) === idx.get(v)) {
      const scc = [];
      let w;
      do {
        w = stack.pop();
        on.delete(w);
        scc.push(w);
      } while (w !== v);
      if (scc.length > 1) out.push(scc.sort());
    }
  };
  for (const v of [...graph.keys()].sort()) if (!idx.has(v)) visit(v);
  return out;
}

/** Every breach of the rules, as lines to print. */
export function checkLayout() {
  const problems = [];
  const src = join(root, 'crate', 'src');
  const { graph: rust, files: rustFiles } = rustGraph(src);
  for (const [file] of rustFiles) {
    if (!readFileSync(file, 'utf8').startsWith('//!')) {
      problems.push(
        `${relative(root, file)}: does not open with a //! comment saying what it owns`,
      );
    }
  }
  for (const scc of cycles(rust)) problems.push(`crate: import cycle: ${scc.join(' <-> ')}`);
  const stage = (m) => m.split('::')[0];
  for (const [mod, deps] of rust) {
    const from = stage(mod);
    const allowed = LAYERS.rust[from];
    if (mod === '' || allowed === undefined) {
      if (mod !== '') problems.push(`crate: module ${mod} is in no stage of LAYERS.rust`);
      continue;
    }
    for (const d of deps) {
      const to = stage(d);
      if (to !== from && !allowed.includes(to)) {
        problems.push(
          `crate: ${mod} uses ${d}, but ${from} may use only ${allowed.join(', ') || 'nothing'}`,
        );
      }
    }
  }
  const web = webGraph(join(root, 'web'));
  for (const file of web.keys()) {
    const text = readFileSync(join(root, file), 'utf8').replace(/^#!.*\n/, '');
    if (!/^\s*(\/\/|\/\*)/.test(text)) {
      problems.push(`${file}: does not open with a comment saying what it owns`);
    }
  }
  for (const scc of cycles(web)) problems.push(`web: import cycle: ${scc.join(' <-> ')}`);
  const webStage = (f) => f.split(sep)[1];
  for (const [file, deps] of web) {
    const from = webStage(file);
    const allowed = LAYERS.web[from] ?? [];
    for (const d of deps) {
      const to = webStage(d);
      if (to !== from && !allowed.includes(to)) {
        problems.push(
          `web: ${file} imports ${d}, but ${from}/ may import only ${allowed.join(', ') || 'nothing'}`,
        );
      }
    }
  }
  return problems;
}

if (isMain(import.meta)) {
  const problems = checkLayout();
  for (const p of problems) console.log(p);
  console.log(problems.length === 0 ? 'layout: ok' : `layout: ${problems.length} problems`);
  process.exit(problems.length === 0 ? 0 : 1);
}

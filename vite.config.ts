// The browser app: Vite serves and bundles web/app (its Web Worker included) with relative URLs,
// so the built dist/app works from any folder or static host; public/ holds the sample model and
// the service worker, which caches the files listed in the precache.json written here.

import { fileURLToPath } from 'node:url';
import { readdirSync } from 'node:fs';
import { relative } from 'node:path';
import { defineConfig, type Plugin } from 'vite';

const here = (path: string): string => fileURLToPath(new URL(path, import.meta.url));

/** Every file below `dir`, as paths relative to `base` with forward slashes. */
function filesBelow(dir: string, base: string): string[] {
  return readdirSync(dir, { withFileTypes: true, recursive: true })
    .filter((entry) => entry.isFile())
    .map((entry) => relative(base, `${entry.parentPath}/${entry.name}`).replaceAll('\\', '/'));
}

/** Writes precache.json: the bundle's files plus public/'s, for public/sw.js to cache. */
function precacheList(): Plugin {
  return {
    name: 'meshmark-precache-list',
    apply: 'build',
    generateBundle(_options, bundle) {
      const publicFiles = filesBelow(here('./public'), here('./public')).filter(
        (file) => file !== 'sw.js',
      );
      // index.html is emitted after this hook runs, so it is named here.
      const files = [...new Set(['index.html', ...Object.keys(bundle), ...publicFiles])].sort();
      this.emitFile({ type: 'asset', fileName: 'precache.json', source: JSON.stringify(files) });
    },
  };
}

export default defineConfig({
  plugins: [precacheList()],
  root: here('./web/app'),
  base: './',
  publicDir: here('./public'),
  build: {
    outDir: here('./dist/app'),
    emptyOutDir: true,
    target: 'es2022',
    // three.js alone is ~700 kB minified; the app is one page, so one bundle is the right shape.
    chunkSizeWarningLimit: 1200,
  },
  worker: { format: 'es' },
  server: { host: '127.0.0.1', port: 5173 },
  preview: { host: '127.0.0.1', port: 4173 },
});

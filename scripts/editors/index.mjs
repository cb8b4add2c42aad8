// The editor harness: given a marked file, puts it through the tools people use (glTF-Transform,
// gltfpack, Blender) and yields each tool's output file. bench-editors.mjs reads them back; the
// robustness bench can take the same outputs as further columns.

import { mkdirSync } from 'node:fs';
import { extname, join } from 'node:path';
import { blenderCases, ensureBlender, runBlender } from './blender.mjs';
import { ensureNpmTool, gltfpackCases, gltfTransformCases, runTool } from './npm-tools.mjs';

export const TOOLS = ['gltf-transform', 'gltfpack', 'blender'];

/** Every case id, by tool, in the order the harness runs them. */
export function caseIds() {
  return {
    'gltf-transform': gltfTransformCases.map((c) => c.id),
    gltfpack: gltfpackCases.map((c) => c.id),
    blender: blenderCases.map((c) => c.id),
  };
}

const slug = (id) => id.replace(/[^A-Za-z0-9.]+/g, '-').replace(/^-|-$/g, '');

/** What each tool reads: glTF-Transform only glTF, gltfpack and Blender OBJ too. */
const reads = {
  'gltf-transform': ['.glb', '.gltf'],
  gltfpack: ['.glb', '.gltf', '.obj'],
  blender: ['.glb', '.gltf', '.obj'],
};

const ready = new Map();
/** Each tool is looked for (and installed) once per process; null when it cannot be had. */
function toolHandle(tool) {
  if (!ready.has(tool)) {
    if (tool === 'blender') ready.set(tool, ensureBlender());
    else ready.set(tool, ensureNpmTool(tool));
  }
  return ready.get(tool);
}

/**
 * Yields one result per case for a marked file on disk: `{ tool, case, file, ok, seconds }`,
 * or `{ tool, case, ok: false, error }` when the tool failed, or `{ tool, case, skipped }` when
 * the tool is not available or does not read this format. Outputs go to `dir`.
 *
 * @param {string} marked path of the marked file (.glb, .gltf or .obj)
 * @param {{ dir: string, tools?: string[], only?: RegExp }} options
 */
export async function* editorOutputs(marked, { dir, tools = TOOLS, only }) {
  mkdirSync(dir, { recursive: true });
  const ext = extname(marked).toLowerCase();
  const pick = (cases) => cases.filter((c) => !only || only.test(c.id));
  for (const tool of tools) {
    const cases = pick(
      tool === 'gltf-transform'
        ? gltfTransformCases
        : tool === 'gltfpack'
          ? gltfpackCases
          : blenderCases,
    );
    if (cases.length === 0) continue;
    if (!reads[tool].includes(ext)) {
      for (const c of cases) yield { tool, case: c.id, skipped: `does not read ${ext}` };
      continue;
    }
    const handle = toolHandle(tool);
    if (!handle) {
      for (const c of cases) yield { tool, case: c.id, skipped: 'not installed' };
      continue;
    }
    if (tool === 'blender') {
      const jobs = cases.map((c) => ({ ...c, output: join(dir, `${slug(c.id)}.${c.format}`) }));
      const results = await runBlender(handle, marked, jobs);
      for (const job of jobs)
        yield { tool, case: job.id, file: job.output, ...results.get(job.id) };
    } else {
      for (const c of cases) {
        const file = join(dir, `${slug(c.id)}.glb`);
        yield { tool, case: c.id, file, ...(await runTool(handle, c.args(marked, file))) };
      }
    }
  }
}

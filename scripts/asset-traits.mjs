// The traits of a test asset that ATTRIBUTION.md reports: welded vertices, parts, border edges,
// UV seams, hard edges, instancing. Read with glTF-Transform for glTF/GLB and a small OBJ reader,
// so the figures do not depend on the meshmark core that they are there to test.

import { readFile } from 'node:fs/promises';
import { extname } from 'node:path';
import { NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { isMain } from './tools.mjs';

/**
 * Triangles of a glTF document's default scene in world space, with per-corner UV and normal
 * where the primitive has them. Instances are counted: a mesh under k nodes gives k copies.
 */
function gltfTriangles(doc) {
  const root = doc.getRoot();
  const scene = root.getDefaultScene() ?? root.listScenes()[0];
  const out = { positions: [], uvs: [], normals: [], corners: [], primitives: 0, nodes: 0 };
  const meshUse = new Map();
  const textured = new Set();
  scene.traverse((node) => {
    const mesh = node.getMesh();
    if (!mesh) return;
    out.nodes++;
    meshUse.set(mesh, (meshUse.get(mesh) ?? 0) + 1);
    const m = node.getWorldMatrix();
    for (const prim of mesh.listPrimitives()) {
      if (prim.getMode() !== 4) continue; // triangles only, as the core reads (strips are rare)
      const pos = prim.getAttribute('POSITION');
      if (!pos) continue;
      out.primitives++;
      const uv = prim.getAttribute('TEXCOORD_0');
      const nrm = prim.getAttribute('NORMAL');
      if (prim.getMaterial()?.getBaseColorTexture()) textured.add(prim.getMaterial());
      const base = out.positions.length / 3;
      const p = [0, 0, 0];
      for (let i = 0; i < pos.getCount(); i++) {
        pos.getElement(i, p);
        out.positions.push(
          m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12],
          m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13],
          m[2] * p[0] + m[6] * p[1] + m[10] * p[2] + m[14],
        );
        out.uvs.push(uv ? uv.getElement(i, [0, 0]).join(',') : '');
        out.normals.push(nrm ? nrm.getElement(i, [0, 0, 0]).join(',') : '');
      }
      const idx = prim.getIndices();
      const n = idx ? idx.getCount() : pos.getCount();
      for (let i = 0; i + 2 < n; i += 3)
        for (let k = 0; k < 3; k++) out.corners.push(base + (idx ? idx.getScalar(i + k) : i + k));
    }
  });
  out.meshes = meshUse.size;
  out.instancedMeshes = [...meshUse.values()].filter((c) => c > 1).length;
  out.texturedMaterials = textured.size;
  return out;
}

/** Triangles of an OBJ (fans for polygons), with its vt / vn per corner. */
function objTriangles(text) {
  const v = [];
  const vt = [];
  const vn = [];
  const out = { positions: [], uvs: [], normals: [], corners: [], primitives: 1, nodes: 1 };
  const key = new Map();
  for (const line of text.split('\n')) {
    const t = line.trim().split(/\s+/);
    if (t[0] === 'v') v.push(t.slice(1, 4).map(Number));
    else if (t[0] === 'vt') vt.push(t.slice(1, 3).join(','));
    else if (t[0] === 'vn') vn.push(t.slice(1, 4).join(','));
    else if (t[0] === 'f') {
      const ids = t.slice(1).map((c) => {
        if (!key.has(c)) {
          const [a, b, n] = c.split('/').map((s) => (s ? Number(s) : 0));
          const at = (arr, i) => (i ? arr[i > 0 ? i - 1 : arr.length + i] : '');
          out.positions.push(...v[a > 0 ? a - 1 : v.length + a]);
          out.uvs.push(at(vt, b) ?? '');
          out.normals.push(at(vn, n) ?? '');
          key.set(c, key.size);
        }
        return key.get(c);
      });
      for (let i = 1; i + 1 < ids.length; i++) out.corners.push(ids[0], ids[i], ids[i + 1]);
    }
  }
  Object.assign(out, { meshes: 1, instancedMeshes: 0, texturedMaterials: vt.length ? 1 : 0 });
  return out;
}

/** Counts over the mesh welded by exact position, as the core welds coincident vertices. */
function weldedTraits(t) {
  const id = new Map();
  const weld = new Int32Array(t.positions.length / 3);
  const uvAt = [];
  const nAt = [];
  let uvSeamVerts = 0;
  let hardVerts = 0;
  for (let i = 0; i < weld.length; i++) {
    const k = `${t.positions[3 * i]},${t.positions[3 * i + 1]},${t.positions[3 * i + 2]}`;
    let w = id.get(k);
    if (w === undefined) {
      w = id.size;
      id.set(k, w);
      uvAt.push(new Set());
      nAt.push(new Set());
    }
    weld[i] = w;
    uvAt[w].add(t.uvs[i]);
    nAt[w].add(t.normals[i]);
  }
  for (let w = 0; w < id.size; w++) {
    if (uvAt[w].size > 1) uvSeamVerts++;
    if (nAt[w].size > 1) hardVerts++;
  }
  // Edges by welded ends; a border edge has one triangle. Parts: connected components.
  const edges = new Map();
  const parent = Int32Array.from({ length: id.size }, (_, i) => i);
  const find = (a) => {
    while (parent[a] !== a) a = parent[a] = parent[parent[a]];
    return a;
  };
  let triangles = 0;
  const used = new Uint8Array(id.size);
  for (let f = 0; f < t.corners.length; f += 3) {
    const c = [weld[t.corners[f]], weld[t.corners[f + 1]], weld[t.corners[f + 2]]];
    if (c[0] === c[1] || c[1] === c[2] || c[0] === c[2]) continue; // degenerate once welded
    triangles++;
    for (let k = 0; k < 3; k++) {
      const a = c[k];
      const b = c[(k + 1) % 3];
      used[a] = 1;
      const e = a < b ? `${a} ${b}` : `${b} ${a}`;
      edges.set(e, (edges.get(e) ?? 0) + 1);
      parent[find(a)] = find(b);
    }
  }
  let borderEdges = 0;
  let nonManifoldEdges = 0;
  for (const n of edges.values()) {
    if (n === 1) borderEdges++;
    else if (n > 2) nonManifoldEdges++;
  }
  const roots = new Set();
  for (let w = 0; w < id.size; w++) if (used[w]) roots.add(find(w));
  // Triangle non-uniformity: the spread of edge lengths, 95th over 5th percentile.
  const wp = new Float64Array(id.size * 3);
  for (let i = 0; i < weld.length; i++)
    for (let k = 0; k < 3; k++) wp[3 * weld[i] + k] = t.positions[3 * i + k];
  const lengths = [];
  for (const e of edges.keys()) {
    const [a, b] = e.split(' ').map(Number);
    lengths.push(
      Math.hypot(
        wp[3 * a] - wp[3 * b],
        wp[3 * a + 1] - wp[3 * b + 1],
        wp[3 * a + 2] - wp[3 * b + 2],
      ),
    );
  }
  lengths.sort((x, y) => x - y);
  const q = (f) => lengths[Math.min(lengths.length - 1, Math.floor(f * lengths.length))];
  return {
    fileVertices: weld.length,
    weldedVertices: id.size,
    triangles,
    components: roots.size,
    borderEdges,
    nonManifoldEdges,
    uvSeamVertices: uvSeamVerts,
    hardEdgeVertices: hardVerts,
    edgeSpread: Number((q(0.95) / Math.max(q(0.05), 1e-30)).toFixed(1)),
  };
}

/** Traits of one asset file (GLB, glTF with its siblings in the same folder, OBJ). */
export async function assetTraits(path) {
  const ext = extname(path).toLowerCase();
  let t;
  if (ext === '.obj') t = objTriangles(await readFile(path, 'utf8'));
  else {
    const io = new NodeIO().registerExtensions(ALL_EXTENSIONS);
    t = gltfTriangles(await io.read(path));
  }
  return {
    ...weldedTraits(t),
    primitives: t.primitives,
    meshNodes: t.nodes,
    meshes: t.meshes,
    instancedMeshes: t.instancedMeshes,
    texturedMaterials: t.texturedMaterials,
  };
}

if (isMain(import.meta)) {
  for (const path of process.argv.slice(2)) {
    try {
      console.log(path, JSON.stringify(await assetTraits(path)));
    } catch (e) {
      console.log(path, 'ERROR', e.message);
    }
  }
}

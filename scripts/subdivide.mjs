// Large benchmark meshes made from the shared ones: every triangle of an OBJ split into n² flat
// triangles (each edge into n segments, shared by both faces), written as binary PLY. Spot split
// 9 ways gives 237,170 vertices, 19 ways 1,057,010: the "250k" and "1M" meshes of `npm run bench`.

import { existsSync, mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { basename, join } from 'node:path';
import { crateDir, mustRun } from './tools.mjs';

/** Reads the vertices and (fan-triangulated) faces of an OBJ file. */
export function readObj(path) {
  return parseObj(readFileSync(path, 'utf8'));
}

/** The vertices and (fan-triangulated) faces of OBJ text. */
export function parseObj(text) {
  const positions = [];
  const triangles = [];
  for (const line of text.split('\n')) {
    const parts = line.trim().split(/\s+/);
    if (parts[0] === 'v') positions.push(parts.slice(1, 4).map(Number));
    else if (parts[0] === 'f') {
      const idx = parts.slice(1).map((p) => {
        const i = parseInt(p.split('/')[0], 10);
        return i > 0 ? i - 1 : positions.length + i;
      });
      for (let k = 1; k + 1 < idx.length; k++) triangles.push([idx[0], idx[k], idx[k + 1]]);
    }
  }
  return { positions, triangles };
}

/** Splits every triangle into n² (vertices on shared edges made once). */
export function subdivide({ positions, triangles }, n) {
  const out = positions.map((p) => [...p]);
  const edges = new Map();
  const lerp = (a, b, t) => a.map((x, i) => x + (b[i] - x) * t);
  const edgePoints = (a, b) => {
    const [lo, hi] = a < b ? [a, b] : [b, a];
    const key = lo * positions.length + hi;
    let ids = edges.get(key);
    if (ids === undefined) {
      ids = [];
      for (let k = 1; k < n; k++) ids.push(out.push(lerp(positions[lo], positions[hi], k / n)) - 1);
      edges.set(key, ids);
    }
    return a < b ? ids : [...ids].reverse();
  };
  const tris = [];
  for (const [a, b, c] of triangles) {
    const grid = new Map();
    const at = (i, j) => grid.get(i * (n + 1) + j);
    grid
      .set(0, a)
      .set(n * (n + 1), b)
      .set(n, c);
    const [ab, ac, bc] = [edgePoints(a, b), edgePoints(a, c), edgePoints(b, c)];
    for (let k = 1; k < n; k++) {
      grid.set(k * (n + 1), ab[k - 1]);
      grid.set(k, ac[k - 1]);
      grid.set((n - k) * (n + 1) + k, bc[k - 1]);
    }
    const [A, B, C] = [positions[a], positions[b], positions[c]];
    for (let i = 1; i < n; i++) {
      for (let j = 1; j < n - i; j++) {
        const p = A.map((x, d) => x + ((B[d] - x) * i) / n + ((C[d] - x) * j) / n);
        grid.set(i * (n + 1) + j, out.push(p) - 1);
      }
    }
    for (let i = 0; i < n; i++) {
      for (let j = 0; j < n - i; j++) {
        tris.push([at(i, j), at(i + 1, j), at(i, j + 1)]);
        if (i + j < n - 1) tris.push([at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
      }
    }
  }
  return { positions: out, triangles: tris };
}

/** A binary little-endian PLY of a mesh (float32 positions, int32 indices). */
export function plyBytes({ positions, triangles }) {
  const header = Buffer.from(
    `ply\nformat binary_little_endian 1.0\nelement vertex ${positions.length}\n` +
      'property float x\nproperty float y\nproperty float z\n' +
      `element face ${triangles.length}\nproperty list uchar int vertex_indices\nend_header\n`,
  );
  const body = Buffer.alloc(positions.length * 12 + triangles.length * 13);
  let o = 0;
  for (const p of positions) for (const x of p) o = body.writeFloatLE(x, o);
  for (const t of triangles) {
    o = body.writeUInt8(3, o);
    for (const i of t) o = body.writeInt32LE(i, o);
  }
  return Buffer.concat([header, body]);
}

/**
 * The path of `source` split n² ways, made once and kept in the system's temp folder.
 *
 * @example
 * ```js
 * const big = subdividedMesh('tests/fixtures/meshes/spot.obj', 19); // 1,057,010 vertices
 * ```
 */
export function subdividedMesh(source, n) {
  const dir = join(tmpdir(), 'meshmark-bench');
  const path = join(dir, `${basename(source, '.obj')}-x${n * n}.ply`);
  if (!existsSync(path)) {
    mkdirSync(dir, { recursive: true });
    writeFileSync(`${path}.tmp`, plyBytes(subdivide(readObj(source), n)));
    renameSync(`${path}.tmp`, path);
  }
  return path;
}

/**
 * A scan-sized mesh: `source` split n² ways with the benchmark's noise at 0.02 % for detail of
 * its own below the facets, made once by the core's native `scan` binary (crate/src/bin/scan.rs)
 * and kept in the system's temp folder; returns its path.
 *
 * @example
 * ```js
 * const scan = scanMesh('tests/fixtures/meshes/stanford-bunny.obj', 17); // 10,037,562 vertices
 * ```
 */
export function scanMesh(source, n) {
  const dir = join(tmpdir(), 'meshmark-bench');
  const path = join(dir, `${basename(source, '.obj')}-scan-x${n * n}.ply`);
  if (!existsSync(path)) {
    mkdirSync(dir, { recursive: true });
    mustRun('cargo', ['build', '--release', '--bin', 'scan'], { cwd: crateDir });
    const target = process.env.CARGO_TARGET_DIR ?? join(crateDir, 'target');
    mustRun(join(target, 'release', 'scan'), [source, '--split', String(n), '--out', path]);
  }
  return path;
}

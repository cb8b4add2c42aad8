// Writes a fixture OBJ mesh in the other formats meshmark reads (ASCII OFF, binary little-endian
// PLY, binary STL), so the CLI is tested on each format without shipping more mesh files.

import { readFileSync } from 'node:fs';

interface Mesh {
  positions: number[][];
  triangles: number[][];
}

/** Reads `v` and `f` lines of an OBJ (fan-triangulating polygons); enough for the fixtures. */
export function readObj(path: string): Mesh {
  const positions: number[][] = [];
  const triangles: number[][] = [];
  for (const line of readFileSync(path, 'utf8').split('\n')) {
    const [tag, ...rest] = line.trim().split(/\s+/);
    if (tag === 'v') positions.push(rest.slice(0, 3).map(Number));
    if (tag === 'f') {
      const ids = rest.map((t) => Number(t.split('/')[0]) - 1);
      for (let i = 1; i + 1 < ids.length; i++) triangles.push([ids[0]!, ids[i]!, ids[i + 1]!]);
    }
  }
  return { positions, triangles };
}

export function toOff({ positions, triangles }: Mesh): Uint8Array {
  const lines = [`OFF`, `${positions.length} ${triangles.length} 0`];
  for (const p of positions) lines.push(p.join(' '));
  for (const t of triangles) lines.push(`3 ${t.join(' ')}`);
  return new TextEncoder().encode(`${lines.join('\n')}\n`);
}

/** The length of a PLY file's header, through "end_header\n". */
export function plyHeaderLength(bytes: Uint8Array): number {
  const text = new TextDecoder('latin1').decode(bytes.subarray(0, 4096));
  return text.indexOf('end_header\n') + 'end_header\n'.length;
}

export function toPly({ positions, triangles }: Mesh): Uint8Array {
  const header =
    `ply\nformat binary_little_endian 1.0\nelement vertex ${positions.length}\n` +
    `property float x\nproperty float y\nproperty float z\n` +
    `element face ${triangles.length}\nproperty list uchar int vertex_indices\nend_header\n`;
  const head = new TextEncoder().encode(header);
  const body = new DataView(new ArrayBuffer(positions.length * 12 + triangles.length * 13));
  let at = 0;
  for (const p of positions) {
    for (const c of p) {
      body.setFloat32(at, c, true);
      at += 4;
    }
  }
  for (const t of triangles) {
    body.setUint8(at, 3);
    at += 1;
    for (const i of t) {
      body.setInt32(at, i, true);
      at += 4;
    }
  }
  const out = new Uint8Array(head.length + body.byteLength);
  out.set(head);
  out.set(new Uint8Array(body.buffer), head.length);
  return out;
}

export function toStl({ positions, triangles }: Mesh): Uint8Array {
  const view = new DataView(new ArrayBuffer(84 + 50 * triangles.length));
  view.setUint32(80, triangles.length, true);
  let at = 84;
  for (const t of triangles) {
    at += 12; // normal left zero; readers recompute it
    for (const i of t) {
      for (const c of positions[i]!) {
        view.setFloat32(at, c, true);
        at += 4;
      }
    }
    at += 2; // attribute byte count
  }
  return new Uint8Array(view.buffer);
}

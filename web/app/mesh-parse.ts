// Fast readers of plain mesh files into flat arrays for display, run in the display worker so a
// million-vertex model never blocks the page: OBJ (positions and faces, in file order), OFF, PLY
// and STL (three's readers), STL's triangle soup welded so it gets smooth normals.

import type { BufferGeometry } from 'three';
import { PLYLoader } from 'three/examples/jsm/loaders/PLYLoader.js';
import { STLLoader } from 'three/examples/jsm/loaders/STLLoader.js';
import { modelExtension } from './files.js';
import { parseOff } from './off.js';

/** A mesh as flat arrays; `index` null means a triangle soup. */
export interface MeshArrays {
  position: Float32Array;
  index: Uint32Array | null;
  normal?: Float32Array;
  color?: Float32Array;
}

/**
 * Reads the `v` and `f` lines of an OBJ: vertices in file order (so an original and its marked
 * copy line up), polygons split into fans, negative (relative) indices resolved.
 */
export function parseObjArrays(text: string): MeshArrays {
  const positions: number[] = [];
  const index: number[] = [];
  let faceNumber = 0;
  let start = 0;
  while (start < text.length) {
    let end = text.indexOf('\n', start);
    if (end < 0) end = text.length;
    const c0 = text.charCodeAt(start);
    const c1 = text.charCodeAt(start + 1);
    // 'v ' and 'f ' only (not vt/vn): 118 'v', 102 'f', 32 space, 9 tab.
    if ((c0 === 118 || c0 === 102) && (c1 === 32 || c1 === 9)) {
      const parts = text
        .slice(start + 2, end)
        .trim()
        .split(/\s+/);
      if (c0 === 118) {
        positions.push(Number(parts[0]), Number(parts[1]), Number(parts[2]));
      } else {
        faceNumber++;
        const count = positions.length / 3;
        const corners = parts.map((part) => {
          const i = parseInt(part, 10);
          const resolved = i < 0 ? count + i : i - 1;
          if (!(resolved >= 0 && resolved < count)) {
            throw new Error(
              `face ${faceNumber} refers to vertex ${part.split('/')[0]}, but there are ${count}`,
            );
          }
          return resolved;
        });
        for (let k = 1; k + 1 < corners.length; k++) {
          index.push(corners[0]!, corners[k]!, corners[k + 1]!);
        }
      }
    }
    start = end + 1;
  }
  return { position: new Float32Array(positions), index: new Uint32Array(index) };
}

/** Merges soup corners at exactly the same position into shared vertices (for smooth normals). */
export function weld(position: Float32Array): MeshArrays {
  const bits = new Uint32Array(position.buffer, position.byteOffset, position.length);
  const seen = new Map<string, number>();
  const merged: number[] = [];
  const index = new Uint32Array(position.length / 3);
  for (let i = 0; i < index.length; i++) {
    const key = `${bits[i * 3]},${bits[i * 3 + 1]},${bits[i * 3 + 2]}`;
    let at = seen.get(key);
    if (at === undefined) {
      at = merged.length / 3;
      seen.set(key, at);
      merged.push(position[i * 3]!, position[i * 3 + 1]!, position[i * 3 + 2]!);
    }
    index[i] = at;
  }
  return { position: new Float32Array(merged), index };
}

function fromGeometry(geometry: BufferGeometry): MeshArrays {
  const get = (name: string): Float32Array | undefined => {
    const attribute = geometry.getAttribute(name);
    return attribute === undefined ? undefined : new Float32Array(attribute.array);
  };
  return {
    position: get('position') ?? new Float32Array(),
    index: geometry.index === null ? null : new Uint32Array(geometry.index.array),
    normal: get('normal'),
    color: get('color'),
  };
}

/** Area-weighted smooth vertex normals of an indexed mesh (here, so the page need not). */
export function vertexNormals(position: Float32Array, index: Uint32Array): Float32Array {
  const normal = new Float32Array(position.length);
  for (let t = 0; t + 2 < index.length; t += 3) {
    const a = index[t]! * 3;
    const b = index[t + 1]! * 3;
    const c = index[t + 2]! * 3;
    const ux = position[b]! - position[a]!;
    const uy = position[b + 1]! - position[a + 1]!;
    const uz = position[b + 2]! - position[a + 2]!;
    const vx = position[c]! - position[a]!;
    const vy = position[c + 1]! - position[a + 1]!;
    const vz = position[c + 2]! - position[a + 2]!;
    const nx = uy * vz - uz * vy;
    const ny = uz * vx - ux * vz;
    const nz = ux * vy - uy * vx;
    for (const v of [a, b, c]) {
      normal[v] = normal[v]! + nx;
      normal[v + 1] = normal[v + 1]! + ny;
      normal[v + 2] = normal[v + 2]! + nz;
    }
  }
  for (let v = 0; v < normal.length; v += 3) {
    const length = Math.hypot(normal[v]!, normal[v + 1]!, normal[v + 2]!) || 1;
    normal[v] = normal[v]! / length;
    normal[v + 1] = normal[v + 1]! / length;
    normal[v + 2] = normal[v + 2]! / length;
  }
  return normal;
}

/**
 * Reads an OBJ, OFF, PLY or STL file into arrays with normals; throws an Error in words when it
 * cannot.
 */
export function parseMesh(name: string, bytes: Uint8Array): MeshArrays {
  const mesh = readArrays(name, bytes);
  if (mesh.normal === undefined && mesh.index !== null) {
    mesh.normal = vertexNormals(mesh.position, mesh.index);
  }
  return mesh;
}

function readArrays(name: string, bytes: Uint8Array): MeshArrays {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  switch (modelExtension(name)) {
    case 'obj':
      return parseObjArrays(new TextDecoder().decode(bytes));
    case 'off':
      return fromGeometry(parseOff(new TextDecoder().decode(bytes)));
    case 'ply':
      return fromGeometry(new PLYLoader().parse(buffer as ArrayBuffer));
    case 'stl': {
      // STL normals are per face: drop them and weld, so the normals come out smooth.
      const soup = new STLLoader().parse(buffer as ArrayBuffer).getAttribute('position');
      return weld(new Float32Array(soup.array));
    }
    default:
      throw new Error('not a format the display worker reads');
  }
}

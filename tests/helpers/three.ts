// three.js in Node for the library tests: a GLB parsed by the real GLTFLoader (textures replaced
// by empty ones, as Node has no image decoder), an OBJ by OBJLoader, and a fixture OBJ as flat
// typed arrays.

import { readFileSync } from 'node:fs';
import { Texture, type BufferGeometry, type Group, type Mesh, type Object3D } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { readObj } from './convert.js';

/** A GLB's default scene as three.js loads it. */
export async function loadGlb(bytes: Uint8Array): Promise<Group> {
  const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
  const loader = new GLTFLoader().register(() => ({
    name: 'node-no-textures',
    loadTexture: () => Promise.resolve(new Texture()),
  }));
  return (await loader.parseAsync(buffer as ArrayBuffer, '')).scene;
}

/** An OBJ file as three.js loads it (non-indexed geometry, normals and UVs per corner). */
export function loadObj(path: string): Group {
  return new OBJLoader().parse(readFileSync(path, 'utf8'));
}

/** The meshes of an object, depth first. */
export function meshesOf(root: Object3D): Mesh[] {
  const out: Mesh[] = [];
  root.traverse((o) => {
    if ((o as Mesh).isMesh) out.push(o as Mesh);
  });
  return out;
}

/** The first mesh's geometry. */
export function firstGeometry(root: Object3D): BufferGeometry {
  const mesh = meshesOf(root)[0];
  if (mesh === undefined) throw new Error('no mesh');
  return mesh.geometry;
}

/** A fixture OBJ as flat arrays: Float64Array positions, Uint32Array indices. */
export function objArrays(path: string): { positions: Float64Array; indices: Uint32Array } {
  const { positions, triangles } = readObj(path);
  return {
    positions: Float64Array.from(positions.flat()),
    indices: Uint32Array.from(triangles.flat()),
  };
}

// Types of scripts/subdivide.mjs for the TypeScript tests that make big meshes with it.

/** A triangle mesh as plain arrays: positions [x, y, z] and vertex-index triples. */
export interface PlainMesh {
  positions: number[][];
  triangles: number[][];
}

/** Reads the vertices and (fan-triangulated) faces of an OBJ file. */
export function readObj(path: string): PlainMesh;

/** The vertices and (fan-triangulated) faces of OBJ text. */
export function parseObj(text: string): PlainMesh;

/** Splits every triangle into n² (vertices on shared edges made once). */
export function subdivide(mesh: PlainMesh, n: number): PlainMesh;

/** A binary little-endian PLY of a mesh (float32 positions, int32 indices). */
export function plyBytes(mesh: PlainMesh): Buffer;

/**
 * The OBJ at `source` with every triangle split into n², as a PLY cached in the system's temp
 * folder; returns its path.
 */
export function subdividedMesh(source: string, n: number): string;

/**
 * The OBJ at `source` split n² ways with 0.02 % noise, made by the core's native `scan` binary
 * and cached as a PLY in the system's temp folder; returns its path.
 */
export function scanMesh(source: string, n: number): string;

// Geometry helpers shared by the viewer, the heat-map and the overlays: the meshes of an object
// in a stable order, their positions, smooth normals for triangle soups, and bounding sizes.

import { Box3, BufferAttribute, BufferGeometry, Mesh, Object3D, Vector3 } from 'three';

/** Every mesh under `object`, in traversal order (the same order for two loads of one format). */
export function meshesOf(object: Object3D): Mesh<BufferGeometry>[] {
  const meshes: Mesh<BufferGeometry>[] = [];
  object.traverse((node) => {
    if (node instanceof Mesh) meshes.push(node as Mesh<BufferGeometry>);
  });
  return meshes;
}

/**
 * Gives `geometry` normals when it has none: an indexed mesh gets three's smooth normals; a
 * triangle soup (three's OBJLoader makes one) gets normals averaged over corners at the same
 * position, so it does not look faceted, without changing the vertex order the heat-map relies on.
 */
export function ensureNormals(geometry: BufferGeometry): void {
  if (geometry.hasAttribute('normal')) return;
  if (geometry.index !== null) {
    geometry.computeVertexNormals();
    return;
  }
  const position = geometry.getAttribute('position');
  const count = position.count;
  const sums = new Map<string, Vector3>();
  const keys: string[] = new Array<string>(count);
  const a = new Vector3();
  const b = new Vector3();
  const c = new Vector3();
  for (let i = 0; i + 2 < count; i += 3) {
    a.fromBufferAttribute(position, i);
    b.fromBufferAttribute(position, i + 1);
    c.fromBufferAttribute(position, i + 2);
    const n = new Vector3().subVectors(c, b).cross(new Vector3().subVectors(a, b)); // area-weighted
    for (let k = 0; k < 3; k++) {
      const j = i + k;
      const key = `${position.getX(j)},${position.getY(j)},${position.getZ(j)}`;
      keys[j] = key;
      const sum = sums.get(key);
      if (sum === undefined) sums.set(key, n.clone());
      else sum.add(n);
    }
  }
  const normals = new Float32Array(count * 3);
  for (let j = 0; j < count; j++) {
    const sum = sums.get(keys[j] ?? '');
    if (sum === undefined) continue;
    sum.normalize();
    normals[j * 3] = sum.x;
    normals[j * 3 + 1] = sum.y;
    normals[j * 3 + 2] = sum.z;
  }
  geometry.setAttribute('normal', new BufferAttribute(normals, 3));
}

/** The bounding box of the geometry in the objects' own (local) coordinates, all meshes pooled. */
export function localBox(object: Object3D): Box3 {
  const box = new Box3();
  for (const mesh of meshesOf(object)) {
    mesh.geometry.computeBoundingBox();
    if (mesh.geometry.boundingBox !== null) box.union(mesh.geometry.boundingBox);
  }
  return box;
}

/** Whether every position of every mesh is a finite number (a broken file may give NaN). */
export function finitePositions(object: Object3D): boolean {
  for (const mesh of meshesOf(object)) {
    const position = mesh.geometry.getAttribute('position');
    for (let i = 0; i < position.count; i++) {
      if (
        !Number.isFinite(position.getX(i)) ||
        !Number.isFinite(position.getY(i)) ||
        !Number.isFinite(position.getZ(i))
      )
        return false;
    }
  }
  return true;
}

/**
 * Vertices of every mesh under `object`, as stored (seam copies counted).
 *
 * @example
 * ```ts
 * vertexCount(model.object); // 3225 for the sample Spot
 * ```
 */
export function vertexCount(object: Object3D): number {
  return meshesOf(object).reduce(
    (sum, mesh) => sum + (mesh.geometry.getAttribute('position')?.count ?? 0),
    0,
  );
}

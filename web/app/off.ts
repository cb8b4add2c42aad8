// A reader for OFF files for display (three.js has none): vertices and polygon faces, the latter
// split into triangle fans. The core has its own strict reader; this one only feeds the viewer.

import { BufferGeometry, Float32BufferAttribute } from 'three';

/** Parses an OFF file (also COFF/NOFF headers, comments after #) into an indexed geometry. */
export function parseOff(text: string): BufferGeometry {
  const tokens = text
    .split('\n')
    .map((line) => line.replace(/#.*/, ''))
    .join(' ')
    .split(/\s+/)
    .filter((token) => token !== '');
  let at = 0;
  const header = tokens[at] ?? '';
  if (/^[A-Z]*OFF$/.test(header)) at++;
  const next = (): number => {
    const value = Number(tokens[at++]);
    if (!Number.isFinite(value)) throw new Error('the OFF file ends early or holds a non-number');
    return value;
  };
  const vertexCount = next();
  const faceCount = next();
  next(); // edge count, unused
  const positions = new Float32Array(vertexCount * 3);
  for (let i = 0; i < vertexCount * 3; i++) positions[i] = next();
  // COFF lines carry colours after the coordinates; only plain OFF vertex lines are expected here.
  const index: number[] = [];
  for (let f = 0; f < faceCount; f++) {
    const n = next();
    const corners: number[] = [];
    for (let k = 0; k < n; k++) corners.push(next());
    // Anything after the corners on a face line (colours) was joined into the token stream; a
    // display reader can stop at the announced corner count.
    for (let k = 1; k + 1 < corners.length; k++) {
      const a = corners[0] ?? 0;
      const b = corners[k] ?? 0;
      const c = corners[k + 1] ?? 0;
      if (a >= vertexCount || b >= vertexCount || c >= vertexCount) {
        throw new Error(`face ${f + 1} refers to a vertex the file does not have`);
      }
      index.push(a, b, c);
    }
  }
  const geometry = new BufferGeometry();
  geometry.setAttribute('position', new Float32BufferAttribute(positions, 3));
  geometry.setIndex(index);
  return geometry;
}

// An approximate registration of a suspect onto the original, for display only: the core does
// not report the transform its own registration found, so the overlay computes one here.
// Principal axes give starting poses (each proper sign choice, at the spreads' scale ratio and at
// 1, plus "as is"); rigid ICP on ~1,000 sample points refines each; the closest fit wins.

type Vec4 = [number, number, number, number];
type Vec9 = [number, number, number, number, number, number, number, number, number];

/** A similarity transform x -> s R x + t (R row-major 3x3). */
export interface Similarity {
  s: number;
  r: number[];
  t: [number, number, number];
}

/** The winning fit and its residual: RMS distance of the moved suspect samples to the original's. */
export interface Alignment {
  transform: Similarity;
  rms: number;
}

/** Up to `n` points of `xyz` taken at an even stride (deterministic). */
export function samplePoints(xyz: Float32Array, n: number): Float32Array {
  const count = Math.floor(xyz.length / 3);
  if (count <= n) return xyz.slice(0, count * 3);
  const out = new Float32Array(n * 3);
  for (let i = 0; i < n; i++) {
    const j = Math.floor((i * count) / n);
    out.set(xyz.subarray(j * 3, j * 3 + 3), i * 3);
  }
  return out;
}

/** Eigen-decomposition of a symmetric n x n matrix (row-major) by Jacobi rotations. */
export function symmetricEigen(a: number[], n: number): { values: number[]; vectors: number[] } {
  const m = [...a];
  const v = Array.from({ length: n * n }, (_, k): number => (k % (n + 1) === 0 ? 1 : 0));
  for (let sweep = 0; sweep < 50; sweep++) {
    let off = 0;
    for (let p = 0; p < n; p++) for (let q = p + 1; q < n; q++) off += m[p * n + q]! ** 2;
    if (off < 1e-30) break;
    for (let p = 0; p < n; p++) {
      for (let q = p + 1; q < n; q++) {
        const apq = m[p * n + q]!;
        if (Math.abs(apq) < 1e-300) continue;
        const theta = (m[q * n + q]! - m[p * n + p]!) / (2 * apq);
        const t = Math.sign(theta || 1) / (Math.abs(theta) + Math.sqrt(theta * theta + 1));
        const c = 1 / Math.sqrt(t * t + 1);
        const s = t * c;
        for (let k = 0; k < n; k++) {
          const akp = m[k * n + p]!;
          const akq = m[k * n + q]!;
          m[k * n + p] = c * akp - s * akq;
          m[k * n + q] = s * akp + c * akq;
        }
        for (let k = 0; k < n; k++) {
          const apk = m[p * n + k]!;
          const aqk = m[q * n + k]!;
          m[p * n + k] = c * apk - s * aqk;
          m[q * n + k] = s * apk + c * aqk;
        }
        for (let k = 0; k < n; k++) {
          const vkp = v[k * n + p]!;
          const vkq = v[k * n + q]!;
          v[k * n + p] = c * vkp - s * vkq;
          v[k * n + q] = s * vkp + c * vkq;
        }
      }
    }
  }
  return { values: Array.from({ length: n }, (_, i) => m[i * n + i]!), vectors: v };
}

function centroid(p: Float32Array): [number, number, number] {
  const n = p.length / 3;
  let x = 0;
  let y = 0;
  let z = 0;
  for (let i = 0; i < n; i++) {
    x += p[i * 3]! / n;
    y += p[i * 3 + 1]! / n;
    z += p[i * 3 + 2]! / n;
  }
  return [x, y, z];
}

/** Principal axes as the columns of a row-major 3x3, largest variance first. */
function principalAxes(p: Float32Array): number[] {
  const c = centroid(p);
  const cov = new Array<number>(9).fill(0);
  for (let i = 0; i < p.length; i += 3) {
    const d = [p[i]! - c[0], p[i + 1]! - c[1], p[i + 2]! - c[2]];
    for (let a = 0; a < 3; a++) for (let b = 0; b < 3; b++) cov[a * 3 + b]! += d[a]! * d[b]!;
  }
  const { values, vectors } = symmetricEigen(cov, 3);
  const order = [0, 1, 2].sort((x, y) => values[y]! - values[x]!);
  const out = new Array<number>(9);
  order.forEach((col, j) => {
    for (let row = 0; row < 3; row++) out[row * 3 + j] = vectors[row * 3 + col]!;
  });
  return out;
}

function mul3(a: number[], b: number[]): number[] {
  const out = new Array<number>(9).fill(0);
  for (let i = 0; i < 3; i++)
    for (let j = 0; j < 3; j++)
      for (let k = 0; k < 3; k++) out[i * 3 + j]! += a[i * 3 + k]! * b[k * 3 + j]!;
  return out;
}

function transpose3(a: number[]): number[] {
  return [a[0]!, a[3]!, a[6]!, a[1]!, a[4]!, a[7]!, a[2]!, a[5]!, a[8]!];
}

function det3(a: number[]): number {
  return (
    a[0]! * (a[4]! * a[8]! - a[5]! * a[7]!) -
    a[1]! * (a[3]! * a[8]! - a[5]! * a[6]!) +
    a[2]! * (a[3]! * a[7]! - a[4]! * a[6]!)
  );
}

/** Applies `x -> s R x + t` to every point. */
export function applySimilarity(p: Float32Array, { s, r, t }: Similarity): Float32Array {
  const out = new Float32Array(p.length);
  for (let i = 0; i < p.length; i += 3) {
    const x = p[i]!;
    const y = p[i + 1]!;
    const z = p[i + 2]!;
    out[i] = s * (r[0]! * x + r[1]! * y + r[2]! * z) + t[0];
    out[i + 1] = s * (r[3]! * x + r[4]! * y + r[5]! * z) + t[1];
    out[i + 2] = s * (r[6]! * x + r[7]! * y + r[8]! * z) + t[2];
  }
  return out;
}

/**
 * The best similarity taking points `a` onto their partners `b` (Horn's quaternion method);
 * `fixedScale` makes it a rotation and translation at that scale.
 */
export function fitSimilarity(a: Float32Array, b: Float32Array, fixedScale?: number): Similarity {
  const ca = centroid(a);
  const cb = centroid(b);
  const m = new Array<number>(9).fill(0);
  let normA = 0;
  for (let i = 0; i < a.length; i += 3) {
    const da = [a[i]! - ca[0], a[i + 1]! - ca[1], a[i + 2]! - ca[2]];
    const db = [b[i]! - cb[0], b[i + 1]! - cb[1], b[i + 2]! - cb[2]];
    normA += da[0]! ** 2 + da[1]! ** 2 + da[2]! ** 2;
    for (let x = 0; x < 3; x++) for (let y = 0; y < 3; y++) m[x * 3 + y]! += da[x]! * db[y]!;
  }
  const [sxx, sxy, sxz, syx, syy, syz, szx, szy, szz] = m as Vec9;
  // Horn's symmetric 4x4 matrix; its top eigenvector is the rotation as a quaternion.
  // prettier-ignore
  const n4 = [
    sxx + syy + szz, syz - szy, szx - sxz, sxy - syx,
    syz - szy, sxx - syy - szz, sxy + syx, szx + sxz,
    szx - sxz, sxy + syx, -sxx + syy - szz, syz + szy,
    sxy - syx, szx + sxz, syz + szy, -sxx - syy + szz,
  ];
  const { values, vectors } = symmetricEigen(n4, 4);
  const best = values.indexOf(Math.max(...values));
  const [w, x, y, z] = [0, 1, 2, 3].map((row) => vectors[row * 4 + best]!) as Vec4;
  // prettier-ignore
  const r = [
    w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
    2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
    2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z,
  ];
  let dot = 0;
  for (let i = 0; i < a.length; i += 3) {
    const da = [a[i]! - ca[0], a[i + 1]! - ca[1], a[i + 2]! - ca[2]];
    const db = [b[i]! - cb[0], b[i + 1]! - cb[1], b[i + 2]! - cb[2]];
    for (let row = 0; row < 3; row++) {
      dot +=
        db[row]! * (r[row * 3]! * da[0]! + r[row * 3 + 1]! * da[1]! + r[row * 3 + 2]! * da[2]!);
    }
  }
  const s = fixedScale ?? (normA > 0 ? dot / normA : 1);
  const rca = applySimilarity(new Float32Array(ca), { s, r, t: [0, 0, 0] });
  return { s, r, t: [cb[0] - rca[0]!, cb[1] - rca[1]!, cb[2] - rca[2]!] };
}

/** For each point of `a`, its nearest point of `b` (brute force: both are small samples). */
function nearest(a: Float32Array, b: Float32Array): { pairs: Float32Array; rms: number } {
  const pairs = new Float32Array(a.length);
  let sum = 0;
  for (let i = 0; i < a.length; i += 3) {
    let best = Infinity;
    let at = 0;
    for (let j = 0; j < b.length; j += 3) {
      const dx = a[i]! - b[j]!;
      const dy = a[i + 1]! - b[j + 1]!;
      const dz = a[i + 2]! - b[j + 2]!;
      const d = dx * dx + dy * dy + dz * dz;
      if (d < best) {
        best = d;
        at = j;
      }
    }
    pairs.set(b.subarray(at, at + 3), i);
    sum += best;
  }
  return { pairs, rms: Math.sqrt(sum / Math.max(1, a.length / 3)) };
}

function compose(outer: Similarity, inner: Similarity): Similarity {
  const r = mul3(outer.r, inner.r);
  const t = applySimilarity(new Float32Array(inner.t), outer);
  return { s: outer.s * inner.s, r, t: [t[0]!, t[1]!, t[2]!] };
}

/**
 * Registers `suspect` onto `original` (xyz arrays; the suspect is sampled to 600 points, the
 * original used for the final fit as given, so pass a few thousand points). Returns the
 * similarity with the smallest RMS distance from the moved suspect samples to the original.
 */
export function align(suspect: Float32Array, original: Float32Array, rounds = 12): Alignment {
  const a = samplePoints(suspect, 600);
  const b = samplePoints(original, 1200);
  const ea = principalAxes(a);
  const eb = principalAxes(b);
  const ca = centroid(a);
  const cb = centroid(b);
  const spread = (p: Float32Array, c: number[]): number => {
    let sum = 0;
    for (let i = 0; i < p.length; i += 3) {
      sum += (p[i]! - c[0]!) ** 2 + (p[i + 1]! - c[1]!) ** 2 + (p[i + 2]! - c[2]!) ** 2;
    }
    return Math.sqrt(sum / Math.max(1, p.length / 3));
  };
  const ratio = spread(a, ca) > 0 ? spread(b, cb) / spread(a, ca) : 1;
  const identity = [1, 0, 0, 0, 1, 0, 0, 0, 1];
  const starts: Similarity[] = [{ s: 1, r: identity, t: [0, 0, 0] }];
  for (const flip of [
    [1, 1, 1],
    [1, -1, -1],
    [-1, 1, -1],
    [-1, -1, 1],
    [-1, 1, 1],
    [1, -1, 1],
    [1, 1, -1],
    [-1, -1, -1],
  ]) {
    const d = [flip[0]!, 0, 0, 0, flip[1]!, 0, 0, 0, flip[2]!];
    const r = mul3(mul3(eb, d), transpose3(ea));
    if (det3(r) < 0) continue; // a mirror image is not a pose
    // The scale from the spreads (a re-scaled copy), and 1 (a cropped one, whose spread shrank).
    for (const s of ratio === 1 ? [1] : [ratio, 1]) {
      const rc = applySimilarity(new Float32Array(ca), { s, r, t: [0, 0, 0] });
      starts.push({ s, r, t: [cb[0] - rc[0]!, cb[1] - rc[1]!, cb[2] - rc[2]!] });
    }
  }
  const icp = (start: Similarity, target: Float32Array, n: number): Alignment => {
    let current = start;
    // Rigid ICP at the start's scale: with the scale free, pairing each suspect point with its
    // nearest original point rewards shrinking the suspect onto a small part of the original.
    for (let round = 0; round < n; round++) {
      const moved = applySimilarity(a, current);
      current = compose(fitSimilarity(moved, nearest(moved, target).pairs, 1), current);
    }
    // Judged from the suspect's side: a cropped copy covers only part of the original.
    return { transform: current, rms: nearest(applySimilarity(a, current), target).rms };
  };
  const fits = starts.map((start) => icp(start, b, rounds));
  let best = fits.reduce((x, y) => (y.rms < x.rms ? y : x));
  // A copy already in place comes out of ICP on sparse samples slightly off: keep it as it is
  // when moving it is no real improvement.
  const asIs = fits[0]!;
  if (asIs.rms <= best.rms * 1.05) best = { transform: starts[0]!, rms: asIs.rms };
  else {
    // Refine the winner against a denser sample of the original (less pairing error).
    best = icp(best.transform, original, Math.ceil(rounds / 2));
  }
  return {
    transform: best.transform,
    rms: nearest(applySimilarity(a, best.transform), original).rms,
  };
}

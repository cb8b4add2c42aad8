// The displacement heat-map: a copy of the marked model whose vertex colours show how far each
// vertex moved, on a perceptual (viridis-like) scale, and the matching legend in % of the diagonal.

import {
  BufferAttribute,
  Color,
  Mesh,
  MeshStandardMaterial,
  DoubleSide,
  type Object3D,
} from 'three';
import type { Displacement } from './displacement.js';
import { meshesOf } from './geometry.js';
import { percent } from '../common/numbers.js';

/** Colour stops from no displacement (first) to the largest (last). */
export const STOPS = ['#440154', '#3b528b', '#21918c', '#5ec962', '#fde725'];
const STOP_COLORS = STOPS.map((hex) => new Color(hex));

/** The colour for `t` in [0, 1], interpolated between the stops (in linear RGB). */
export function rampColor(t: number, out = new Color()): Color {
  const x = Math.min(1, Math.max(0, Number.isFinite(t) ? t : 0)) * (STOP_COLORS.length - 1);
  const i = Math.min(STOP_COLORS.length - 2, Math.floor(x));
  const a = STOP_COLORS[i] ?? STOP_COLORS[0]!;
  const b = STOP_COLORS[i + 1] ?? a;
  return out.copy(a).lerp(b, x - i);
}

/** A copy of `marked` (geometry copied, so the original stays untouched) coloured by `d`. */
export function heatObject(marked: Object3D, d: Displacement): Object3D {
  const copy = marked.clone(true);
  const color = new Color();
  const top = d.p99 > 0 ? d.p99 : d.max;
  const scale = top > 0 ? 1 / top : 0;
  meshesOf(copy).forEach((mesh, i) => {
    const values = d.values[i];
    if (values === undefined) return;
    const geometry = mesh.geometry.clone();
    const colors = new Float32Array(values.length * 3);
    values.forEach((v, j) => {
      rampColor(v * scale, color);
      colors[j * 3] = color.r;
      colors[j * 3 + 1] = color.g;
      colors[j * 3 + 2] = color.b;
    });
    geometry.setAttribute('color', new BufferAttribute(colors, 3));
    (mesh as Mesh).geometry = geometry;
    mesh.material = new MeshStandardMaterial({
      vertexColors: true,
      roughness: 0.9,
      metalness: 0,
      side: DoubleSide,
    });
  });
  return copy;
}

/**
 * Fills `legend` with the colour bar and its labels (0, half and the top of the scale, the 99th
 * percentile, in % of the diagonal).
 */
export function drawLegend(legend: HTMLElement, d: Displacement): void {
  const top = d.p99 > 0 ? d.p99 : d.max;
  legend.replaceChildren();
  const bar = document.createElement('div');
  bar.className = 'legend-bar';
  bar.style.background = `linear-gradient(to right, ${STOPS.join(', ')})`;
  bar.setAttribute('role', 'img');
  bar.setAttribute(
    'aria-label',
    `Colour scale from 0 (dark purple) to ${percent(top)} or more of the diagonal (yellow)`,
  );
  const labels = document.createElement('div');
  labels.className = 'legend-labels';
  for (const text of ['0 %', percent(top / 2), `≥ ${percent(top)}`]) {
    const label = document.createElement('span');
    label.textContent = text;
    labels.append(label);
  }
  const caption = document.createElement('p');
  caption.className = 'legend-caption';
  caption.textContent =
    `Vertex displacement in % of the bounding-box diagonal: RMS ${percent(d.rms)}, ` +
    `largest ${percent(d.max)}; yellow marks the top 1 % of vertices.`;
  legend.append(bar, labels, caption);
}

// The Verify section's picture: the suspect drawn over the original, moved by the transform the
// core's registration found (the informed report's `transform`) once the check has run, with a
// switch back to the files as they are; in a bigger file, the place the mark was found in is lit
// and the rest greyed.

import {
  Box3,
  Float32BufferAttribute,
  Group,
  Matrix4,
  MeshStandardMaterial,
  Vector3,
  type Object3D,
} from 'three';
import type { ExtractReport } from '../lib/index.js';
import { percent } from '../common/numbers.js';
import { readBytes, type ModelSet } from './files.js';
import { meshesOf } from './geometry.js';
import { loadModel, type LoadedModel } from './model-load.js';
import { createViewer } from './viewer.js';

/** Colours of the overlay: the original a translucent blue-grey, the suspect solid orange. */
function paint(object: Object3D, color: number, opacity: number): void {
  for (const mesh of meshesOf(object)) {
    mesh.material = new MeshStandardMaterial({
      color,
      roughness: 0.6,
      transparent: opacity < 1,
      opacity,
      depthWrite: opacity === 1,
      // The translucent original is pushed back in depth: where the suspect lies on it, the
      // suspect wins cleanly instead of flickering with it; where it does not, the original shows.
      polygonOffset: opacity < 1,
      polygonOffsetFactor: 2,
      polygonOffsetUnits: 2,
    });
  }
}

/**
 * Lights the suspect where it lies on the original once moved by `aligned` (inside the
 * original's box, grown by 2 % of its diagonal) and greys the rest, by vertex colours: the place
 * of a bigger file the mark was found in. Returns how many of the suspect's vertices are lit.
 *
 * @example
 * ```ts
 * const { lit, total } = highlightPlace(suspect.object, original.object, transformOf(report)!);
 * ```
 */
export function highlightPlace(
  suspect: Object3D,
  original: Object3D,
  aligned: Matrix4,
): { lit: number; total: number } {
  const box = new Box3().setFromObject(original);
  box.expandByScalar(0.02 * box.getSize(new Vector3()).length());
  suspect.updateMatrixWorld(true);
  const p = new Vector3();
  let lit = 0;
  let total = 0;
  for (const mesh of meshesOf(suspect)) {
    const position = mesh.geometry.getAttribute('position');
    const toOriginal = aligned.clone().multiply(mesh.matrixWorld);
    const colors = new Float32Array(position.count * 3);
    for (let i = 0; i < position.count; i++) {
      const inside = box.containsPoint(p.fromBufferAttribute(position, i).applyMatrix4(toOriginal));
      // Orange where the mark was found, light grey elsewhere.
      colors.set(inside ? [0.94, 0.48, 0.25] : [0.72, 0.72, 0.72], 3 * i);
      lit += inside ? 1 : 0;
    }
    total += position.count;
    mesh.geometry.setAttribute('color', new Float32BufferAttribute(colors, 3));
    const material = mesh.material as MeshStandardMaterial;
    material.color.set(0xffffff);
    material.vertexColors = true;
    material.needsUpdate = true;
  }
  return { lit, total };
}

/**
 * The registration's transform as a three.js matrix, when the report has one (an informed read):
 * it maps suspect coordinates onto the original's.
 */
export function transformOf(report: ExtractReport): Matrix4 | undefined {
  const matrix = report.transform?.matrix;
  if (matrix?.length !== 16) return undefined;
  return new Matrix4().fromArray(matrix);
}

/** The elements the overlay drives. */
export interface OverlayElements {
  canvas: HTMLCanvasElement;
  frame: HTMLButtonElement;
  note: HTMLElement;
  align: HTMLInputElement;
  alignLabel: HTMLElement;
}

/** Wires the overlay view; returns the function that (re)draws it for the files chosen. */
export function setupOverlay(
  ui: OverlayElements,
): (suspect?: ModelSet, original?: ModelSet, report?: ExtractReport) => Promise<void> {
  const viewer = createViewer(ui.canvas, ui.note);
  ui.frame.addEventListener('click', () => viewer?.frame());
  let shown: LoadedModel[] = [];
  let placeSuspect: (() => void) | undefined;
  ui.align.addEventListener('change', () => placeSuspect?.());
  let generation = 0;

  return async (suspect, original, report) => {
    const mine = ++generation; // a newer call (another file dropped) wins over this one
    for (const model of shown) model.dispose();
    shown = [];
    viewer?.show([]);
    ui.alignLabel.hidden = true;
    placeSuspect = undefined;
    if (suspect === undefined) return;
    const sets = original !== undefined ? [suspect, original] : [suspect];
    try {
      const models = await Promise.all(
        sets.map(async (set) => loadModel(set.main.name, await readBytes(set.main), set.resources)),
      );
      if (mine !== generation) {
        for (const model of models) model.dispose();
        return;
      }
      const [s, o] = models;
      if (s === undefined) return;
      shown = models;
      paint(s.object, 0xf07b3f, 1);
      if (o === undefined) {
        viewer?.show([s.object]);
        ui.note.textContent = 'The suspect; add the original to see one over the other.';
        return;
      }
      paint(o.object, 0x7f9cc7, 0.35);
      // The suspect hangs under a holder whose matrix is the registration, so it can be undone.
      const holder = new Group();
      holder.matrixAutoUpdate = false;
      holder.add(s.object);
      const aligned = report !== undefined ? transformOf(report) : undefined;
      if (aligned === undefined) {
        // Nothing to move it by until the check has registered one onto the other.
        ui.note.textContent =
          'Suspect (orange) over the original (translucent blue), as they are in their files; ' +
          'Verify registers one onto the other.';
        viewer?.show([o.object, holder]);
        return;
      }
      const rms = report?.registrationRmsPercent;
      let words =
        rms !== undefined
          ? `registered by the check (residual ${percent(rms)} of the diagonal)`
          : 'registered by the check';
      if (report?.part !== undefined) {
        // Only the place the mark was read in was registered: show where it is in the file.
        const { lit, total } = highlightPlace(s.object, o.object, aligned);
        const share = Math.round((100 * lit) / Math.max(total, 1));
        words += `; the mark was found in “${report.part}”, lit orange (${share} % of the file’s vertices), the rest grey`;
      }
      placeSuspect = () => {
        holder.matrix.copy(ui.align.checked ? aligned : new Matrix4());
        holder.matrixWorldNeedsUpdate = true;
        viewer?.render();
        ui.note.textContent = ui.align.checked
          ? `Suspect (orange) over the original (translucent blue), ${words}.`
          : 'Suspect (orange) over the original (translucent blue), as they are in their files.';
      };
      ui.alignLabel.hidden = false;
      placeSuspect();
      viewer?.show([o.object, holder]);
    } catch (error) {
      if (mine === generation) {
        ui.note.textContent = `Cannot show the models: ${error instanceof Error ? error.message : String(error)}`;
      }
    }
  };
}

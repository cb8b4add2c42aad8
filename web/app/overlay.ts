// The Verify section's picture: the suspect drawn over the original, moved by the transform the
// core's registration found (the informed report's `transform`) once the check has run, with a
// switch back to the files as they are.

import { Group, Matrix4, MeshStandardMaterial, type Object3D } from 'three';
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
      const words =
        rms !== undefined
          ? `registered by the check (residual ${percent(rms)} of the diagonal)`
          : 'registered by the check';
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

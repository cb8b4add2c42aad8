// The Compare section: the original and the marked copy side by side or under a swipe, and the
// displacement heat-map on the marked mesh with its legend, so a user sees that nothing visible
// changed and where the mark sits.

import { byId } from './dom.js';
import { displacement } from './displacement.js';
import { meshesOf } from './geometry.js';
import { drawLegend, heatObject } from './heatmap.js';
import type { Marked } from './mark.js';
import { loadModel, type LoadedModel } from './model-load.js';
import { createViewer, type Layout } from './viewer.js';
import { percent } from '../common/numbers.js';

type Mode = 'side' | 'swipe' | 'heat';

/** Wires the Compare section; returns the function that shows a new mark. */
export function setupCompare(): (marked: Marked) => Promise<void> {
  const ui = {
    empty: byId('compare-empty', HTMLElement),
    body: byId('compare-body', HTMLElement),
    swipeLabel: byId('compare-swipe-label', HTMLElement),
    swipe: byId('compare-swipe', HTMLInputElement),
    line: byId('compare-line', HTMLElement),
    legend: byId('heat-legend', HTMLElement),
    note: byId('compare-note', HTMLElement),
    canvas: byId('compare-canvas', HTMLCanvasElement),
    frame: byId('compare-frame', HTMLButtonElement),
    tagLeft: byId('compare-tag-left', HTMLElement),
    tagRight: byId('compare-tag-right', HTMLElement),
  };
  const modes = [...document.querySelectorAll<HTMLInputElement>('input[name="compare-mode"]')];
  const viewer = createViewer(ui.canvas, ui.note);
  ui.frame.addEventListener('click', () => viewer?.frame());
  let models: LoadedModel[] = [];
  let heat: ReturnType<typeof heatObject> | undefined;

  const mode = (): Mode => (modes.find((input) => input.checked)?.value ?? 'side') as Mode;

  function apply(): void {
    const [original, marked] = models;
    if (viewer === undefined || original === undefined || marked === undefined) return;
    const m = mode();
    ui.swipeLabel.hidden = m !== 'swipe';
    ui.line.hidden = m !== 'swipe';
    ui.legend.hidden = m !== 'heat' || heat === undefined;
    ui.tagLeft.hidden = m === 'heat';
    ui.tagRight.hidden = m === 'heat';
    ui.body.dataset.mode = m;
    const at = ui.swipe.valueAsNumber / 100;
    ui.line.style.left = `${at * 100}%`;
    if (m === 'heat' && heat !== undefined) {
      viewer.show([heat], [], false);
      viewer.setLayout({ kind: 'single' });
      return;
    }
    viewer.show([original.object], [marked.object], false);
    const layout: Layout = m === 'side' ? { kind: 'side' } : { kind: 'swipe', at };
    viewer.setLayout(layout);
  }
  for (const input of modes) input.addEventListener('change', apply);
  ui.swipe.addEventListener('input', apply);
  // The swipe line can be dragged too (the slider stays the keyboard way to move it).
  ui.line.addEventListener('pointerdown', (event) => {
    ui.line.setPointerCapture(event.pointerId);
    event.preventDefault();
  });
  ui.line.addEventListener('pointermove', (event) => {
    if (!ui.line.hasPointerCapture(event.pointerId)) return;
    const box = ui.canvas.getBoundingClientRect();
    const at = Math.min(1, Math.max(0, (event.clientX - box.left) / box.width));
    ui.swipe.value = String(Math.round(at * 100));
    apply();
  });

  return async (marked: Marked) => {
    for (const model of models) model.dispose();
    models = [];
    // The heat-map has its own geometry copies and materials: free them as well.
    if (heat !== undefined) {
      for (const mesh of meshesOf(heat)) {
        mesh.geometry.dispose();
        for (const material of [mesh.material].flat()) material.dispose();
      }
    }
    heat = undefined;
    ui.empty.hidden = true;
    ui.body.hidden = false;
    ui.note.textContent = 'Preparing the comparison…';
    try {
      const original = await loadModel(
        marked.original.main.name,
        marked.originalBytes,
        marked.original.resources,
      );
      // The marked copy with the files dropped alongside the original, its rewritten ones first.
      const resources = new Map<string, Blob>(marked.original.resources);
      for (const file of marked.extras) {
        resources.set(file.name, new Blob([file.bytes as Uint8Array<ArrayBuffer>]));
      }
      const copy = await loadModel(marked.name, marked.bytes, resources);
      models = [original, copy];
      try {
        const d = displacement(original.object, copy.object);
        heat = heatObject(copy.object, d);
        drawLegend(ui.legend, d);
        // About 0.1 % of the diagonal is a pixel or less for a model that fills the view.
        const seen =
          d.max < 0.1
            ? 'under a pixel in this view, far below what the eye can see'
            : 'swipe across a smooth, shiny part to judge whether it shows';
        ui.note.textContent =
          `Largest vertex displacement ${percent(d.max)} of the diagonal: ${seen}. ` +
          'The heat-map shows where the mark sits.';
      } catch (error) {
        ui.note.textContent = `No heat-map: ${error instanceof Error ? error.message : String(error)}.`;
      }
      viewer?.show([original.object], [copy.object], true);
      apply();
    } catch (error) {
      ui.note.textContent = `Cannot show the comparison: ${error instanceof Error ? error.message : String(error)}`;
    }
  };
}

// A section's 3D view as the page shows it beside the controls: the canvas and the bar under it
// (Frame to fit, the section's own switches, a live note), made here the same for Mark and Verify
// from the page's `#PREFIX-view`, which index.html would otherwise write out twice.

import { byId, element } from './dom.js';

/** The elements of one view. */
export interface ViewElements {
  canvas: HTMLCanvasElement;
  frame: HTMLButtonElement;
  note: HTMLElement;
}

/**
 * Makes section `prefix`'s view inside the page's `#PREFIX-view`: the canvas (focusable, named
 * `label` for screen readers) and the bar with the Frame to fit button, then whatever the slot
 * held (Verify's Align switch), then the note (a live region, first saying `note`); ids
 * `PREFIX-canvas`, `PREFIX-frame` and `PREFIX-view-note`.
 */
export function viewElements(prefix: string, label: string, note = ''): ViewElements {
  const slot = byId(`${prefix}-view`, HTMLDivElement);
  const ui = {
    canvas: element('canvas', { id: `${prefix}-canvas`, tabindex: '0', 'aria-label': label }),
    frame: element(
      'button',
      { type: 'button', class: 'secondary', id: `${prefix}-frame` },
      'Frame to fit',
    ),
    note: element(
      'span',
      { class: 'view-note', id: `${prefix}-view-note`, 'aria-live': 'polite' },
      note,
    ),
  };
  const bar = element('div', { class: 'view-bar' });
  bar.append(ui.frame, ...slot.children, ui.note);
  slot.replaceChildren(ui.canvas, bar);
  return ui;
}

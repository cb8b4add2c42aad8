// One running operation as the page shows it: a status line (aria-live), a progress bar
// (indeterminate, or step i of n), elapsed time, a Cancel button, and the error box, made here
// the same for every section. Each section owns one Task, so a long robustness run does not block
// marking or verifying.

import { failureText } from '../common/messages.js';
import { MeshmarkError } from '../lib/index.js';
import { Cancelled, CoreClient } from './core-client.js';
import { byId, element } from './dom.js';

/** The elements a task drives. */
export interface TaskElements {
  status: HTMLElement;
  progress: HTMLProgressElement;
  elapsed: HTMLElement;
  cancel: HTMLButtonElement;
  error: HTMLElement;
}

/**
 * Makes section `prefix`'s task elements, the same in every section: the status line (a live
 * region), progress bar, elapsed time and Cancel button inside the page's empty
 * `#PREFIX-task`, and the error box (an alert) right after it; ids `PREFIX-status`,
 * `-progress`, `-elapsed`, `-cancel` and `-error`.
 */
export function taskElements(prefix: string): TaskElements {
  const slot = byId(`${prefix}-task`, HTMLDivElement);
  const id = (part: string): string => `${prefix}-${part}`;
  const ui = {
    status: element('p', {
      class: 'status',
      id: id('status'),
      role: 'status',
      'aria-live': 'polite',
    }),
    progress: element('progress', { id: id('progress'), 'aria-label': 'Progress', hidden: '' }),
    elapsed: element('span', { class: 'elapsed', id: id('elapsed') }),
    cancel: element(
      'button',
      { type: 'button', class: 'secondary', id: id('cancel'), hidden: '' },
      'Cancel',
    ),
    error: element('p', { class: 'error', id: id('error'), role: 'alert', hidden: '' }),
  };
  slot.replaceChildren(ui.status, ui.progress, ui.elapsed, ui.cancel);
  slot.after(ui.error);
  return ui;
}

/** The error line for a failed operation on the file(s) named by `label`. */
export function failure(label: string, error: unknown): string {
  if (error instanceof MeshmarkError) return failureText(label, error);
  return `${label}: ${error instanceof Error ? error.message : String(error)}`;
}

/** Drives the status elements of one section around calls to its core worker. */
export class Task {
  private started = 0;
  private timer: number | undefined;
  private readonly ui: TaskElements;

  /**
   * The task of section `prefix` (`mark`, `verify`, `robust`: see {@link taskElements}), with
   * its own core worker `core`.
   */
  constructor(
    prefix: string,
    readonly core: CoreClient = new CoreClient(),
  ) {
    this.ui = taskElements(prefix);
    this.ui.cancel.addEventListener('click', () => core.cancel());
  }

  /** Shows `message` in the error box, or hides the box when `message` is undefined. */
  showError(message?: string): void {
    this.ui.error.textContent = message ?? '';
    this.ui.error.hidden = message === undefined;
  }

  /** Sets the status line (read out by screen readers). */
  say(text: string): void {
    this.ui.status.textContent = text;
  }

  /** Shows progress `done` of `total`, or an indeterminate bar when `total` is undefined. */
  progress(done?: number, total?: number): void {
    if (total === undefined || done === undefined) this.ui.progress.removeAttribute('value');
    else {
      this.ui.progress.max = total;
      this.ui.progress.value = done;
    }
  }

  /**
   * Runs `work` with the progress shown and Cancel offered. Resolves to its result, or to
   * undefined when it failed (the error box says why, naming `label`) or was cancelled.
   */
  async run<T>(label: string, status: string, work: () => Promise<T>): Promise<T | undefined> {
    this.showError();
    this.say(status);
    this.progress();
    this.ui.progress.hidden = false;
    this.ui.cancel.hidden = false;
    this.started = performance.now();
    this.ui.elapsed.textContent = '';
    this.timer = window.setInterval(() => {
      const s = Math.round((performance.now() - this.started) / 1000);
      this.ui.elapsed.textContent = `${s} s`;
    }, 1000);
    try {
      return await work();
    } catch (error) {
      if (error instanceof Cancelled) this.say('Cancelled.');
      else {
        this.say('');
        this.showError(failure(label, error));
      }
      return undefined;
    } finally {
      window.clearInterval(this.timer);
      this.ui.elapsed.textContent = '';
      this.ui.progress.hidden = true;
      this.ui.cancel.hidden = true;
    }
  }

  /** Whether the worker is busy. */
  get busy(): boolean {
    return this.core.busy;
  }
}

// The progress bar of long runs, on stderr and only when stderr is a terminal, so that scripts
// (which pipe stderr) see exactly the lines they always did. Rendering is a pure function.

import type { Progress } from '../lib/index.js';

/** What the bar shows: the core's current phase and, in batch mode, the copies done. */
export interface ProgressState {
  /** The core's phase: "spectra", "mark", "write", "registration". */
  phase: string;
  done: number;
  total: number;
  /** Copies finished of all copies, in batch mode. */
  copies?: { done: number; total: number };
  /** Seconds since the run started. */
  elapsed: number;
}

const PHASE_WORDS: Record<string, string> = {
  spectra: 'spectra',
  mark: 'marking',
  write: 'writing',
  registration: 'registering',
};

function bar(fraction: number, width: number): string {
  const filled = Math.round(Math.min(1, Math.max(0, fraction)) * width);
  return `[${'#'.repeat(filled)}${'-'.repeat(width - filled)}]`;
}

/**
 * One line of progress, at most `columns - 1` characters wide (so the terminal never wraps it),
 * with no escape codes: e.g. `copies [####------] 3/10 · marking · 12 s`. The bar follows the
 * copies in batch mode, else the phase.
 */
export function progressLine(state: ProgressState, columns: number): string {
  const phase = PHASE_WORDS[state.phase] ?? state.phase;
  const time = `${Math.floor(state.elapsed)} s`;
  const [label, done, total, rest] =
    state.copies === undefined
      ? [phase, state.done, state.total, time]
      : [
          'copies',
          state.copies.done,
          state.copies.total,
          state.phase === 'spectra' ? `${phase} ${state.done}/${state.total} · ${time}` : time,
        ];
  const count = `${done}/${total}`;
  const width = Math.min(30, columns - 1 - `${label} [] ${count} · ${rest}`.length);
  const line =
    width >= 5
      ? `${label} ${bar(total > 0 ? done / total : 0, width)} ${count} · ${rest}`
      : `${label} ${count} · ${rest}`;
  return line.slice(0, Math.max(0, columns - 1));
}

/** A stream the bar can draw on: stderr when it is a terminal. */
export interface Terminal {
  write(text: string): unknown;
  columns?: number;
}

/** Draws {@link progressLine} over itself at most ten times a second; `clear()` removes it. */
export class ProgressBar {
  private state: ProgressState = { phase: '', done: 0, total: 0, elapsed: 0 };
  private lastDraw = 0;
  private drawn = false;
  private readonly started = performance.now();

  private constructor(private readonly terminal: Terminal) {}

  /** A bar on stderr if stderr is a terminal, else undefined (nothing is ever drawn). */
  static forStderr(): ProgressBar | undefined {
    return process.stderr.isTTY ? new ProgressBar(process.stderr) : undefined;
  }

  /** The library's `onProgress` callback. */
  readonly phase = ({ phase, done, total }: Progress): void => {
    this.state = { ...this.state, phase, done, total };
    this.draw(false);
  };

  /** Copies done of total, in batch mode. */
  copies(done: number, total: number): void {
    this.state = { ...this.state, copies: { done, total } };
    this.draw(true);
  }

  private draw(force: boolean): void {
    const now = performance.now();
    if (!force && now - this.lastDraw < 100) return;
    this.lastDraw = now;
    this.state.elapsed = (now - this.started) / 1000;
    // \r back to the start, the line, \x1b[K erases what a longer earlier line left.
    this.terminal.write(`\r${progressLine(this.state, this.terminal.columns || 80)}\x1b[K`);
    this.drawn = true;
  }

  /** Erases the bar, so the summary prints on a clean line. */
  clear(): void {
    if (this.drawn) this.terminal.write('\r\x1b[K');
    this.drawn = false;
  }
}

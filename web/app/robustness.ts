// The Robustness section: attacks the marked copy in the worker, level by level (noise,
// smoothing, quantization, simplification, cropping), reads the mark back after each, and plots
// bit errors against attack strength as it goes. Cancellable; one level per attack by default where
// two would take more than a minute (big meshes).

import type { AttackSpec, ExtractReport } from '../lib/index.js';
import { Cancelled } from './core-client.js';
import { byId } from './dom.js';
import { download } from './drop.js';
import type { Marked } from './mark.js';
import { plotSvg, survival, type PlotSeries } from './plot.js';
import { failure, Task } from './task.js';

/** The attacks the report offers, with the names people know them by. */
export const ATTACKS: Record<string, string> = {
  noise: 'Noise',
  smooth: 'Smoothing',
  quantize: 'Quantization',
  simplify: 'Simplification',
  crop: 'Cropping',
};

/**
 * Seconds one step (attack + read) takes, estimated from the mark's time: an informed read costs
 * about what the embed did (measured on the bunny), a blind one about 60 % more.
 */
export function stepSeconds(embedSeconds: number, blind: boolean): number {
  return embedSeconds * (blind ? 1.6 : 1);
}

/**
 * The plan a run starts with: two levels per attack when that takes about a minute or less,
 * else one (a big mesh: a read takes many seconds there).
 */
export function defaultPlan(embedSeconds: number, attacks: number): 'quick' | 'one' {
  return attacks * 2 * stepSeconds(embedSeconds, false) <= 60 ? 'quick' : 'one';
}

/** The levels run for `spec` under the chosen plan: all, two (mild and middle) or one (middle). */
export function planLevels(levels: number[], plan: string): number[] {
  if (plan === 'all' || levels.length <= 1) return levels;
  const middle = levels[Math.ceil((levels.length - 1) / 2)] ?? levels[0]!;
  if (plan === 'one') return [middle];
  return [levels[0]!, middle];
}

/** " (about 40 s left)" once a step has been timed, else "". */
export function remaining(done: number, total: number, elapsedMs: number): string {
  if (done === 0 || done >= total) return '';
  const left = Math.round(((elapsedMs / done) * (total - done)) / 1000);
  return ` (about ${left < 60 ? `${left} s` : `${Math.round(left / 60)} min`} left)`;
}

/** One attack and what reading the mark after it gave, as the downloadable results list it. */
interface StepResult {
  attack: string;
  level: number;
  unit: string;
  attacked: { vertices: number; faces: number };
  informed: Read;
  blind?: Read;
}

interface Read {
  detected: boolean;
  bitErrors?: number;
  pValue: number;
}

function readOf(report: ExtractReport): Read {
  return { detected: report.detected, bitErrors: report.bitErrors, pValue: report.pValue };
}

interface Run {
  spec: AttackSpec;
  levels: number[];
  series: PlotSeries[];
  figure: HTMLElement;
}

/** Wires the Robustness section; returns the function that points it at a new mark. */
export function setupRobustness(): (marked: Marked) => void {
  const ui = {
    empty: byId('robust-empty', HTMLElement),
    form: byId('robust-form', HTMLFormElement),
    attacks: byId('robust-attacks', HTMLFieldSetElement),
    levels: byId('robust-levels', HTMLSelectElement),
    blind: byId('robust-blind', HTMLInputElement),
    run: byId('robust-run', HTMLButtonElement),
    plan: byId('robust-plan', HTMLElement),
    plots: byId('robust-plots', HTMLElement),
    download: byId('robust-download', HTMLAnchorElement),
  };
  const task = new Task('robust');
  const { core } = task;
  let suite: AttackSpec[] = [];
  let target: Marked | undefined;

  const chosen = (): AttackSpec[] => {
    const on = new Set(
      [...ui.attacks.querySelectorAll<HTMLInputElement>('input:checked')].map((i) => i.value),
    );
    return suite.filter((spec) => on.has(spec.name));
  };
  const steps = (): number =>
    chosen().reduce((n, spec) => n + planLevels(spec.levels, ui.levels.value).length, 0);
  const describePlan = (): void => {
    if (target === undefined) return;
    const n = steps();
    const each = stepSeconds(target.seconds, ui.blind.checked);
    ui.plan.textContent =
      `${n} step${n === 1 ? '' : 's'}, each an attack on ${target.name} and a read of the mark ` +
      `(about ${Math.max(1, Math.round(n * each))} s in all on this model).`;
    ui.run.disabled = n === 0 || task.busy;
  };
  ui.form.addEventListener('change', describePlan);

  async function loadSuite(): Promise<void> {
    if (suite.length > 0) return;
    const result = await task.run('The attack suite', 'Loading the attack suite…', () =>
      core.send<'suite'>({ op: 'suite' }),
    );
    suite = (result?.suite ?? []).filter((spec) => spec.name in ATTACKS);
    task.say('');
    ui.attacks.replaceChildren(ui.attacks.querySelector('legend') ?? '');
    for (const spec of suite) {
      const label = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.value = spec.name;
      box.checked = true;
      label.append(box, ` ${ATTACKS[spec.name] ?? spec.name}`);
      ui.attacks.append(label);
    }
  }

  function figureFor(spec: AttackSpec, levels: number[]): Run {
    const figure = document.createElement('figure');
    figure.className = 'plot';
    const labels = levels.map((level) => String(level));
    const series: PlotSeries[] = [
      {
        label: 'with the original',
        className: 'informed',
        points: labels.map((level) => ({ level })),
      },
    ];
    if (ui.blind.checked) {
      series.push({
        label: 'blind',
        className: 'blind',
        points: labels.map((level) => ({ level })),
      });
    }
    ui.plots.append(figure);
    const run = { spec, levels, series, figure };
    draw(run);
    return run;
  }

  function draw(run: Run): void {
    const caption = document.createElement('figcaption');
    const lines = run.series.map((s) => s.label).join(' (blue) and ');
    const verdicts = run.series
      .map((s) => [s.label, survival(s)] as const)
      .filter(([, words]) => words !== '')
      .map(([label, words]) => `${label}: ${words}`);
    const unit = run.spec.unit ? ` (${run.spec.unit})` : '';
    caption.textContent =
      `${ATTACKS[run.spec.name] ?? run.spec.name}: bit errors of 64, read ${lines}` +
      `${run.series.length > 1 ? ' (orange)' : ''}; a hollow marker means not detected.` +
      (verdicts.length > 0 ? ` ${verdicts.join('; ')}${unit}.` : '');
    run.figure.innerHTML = plotSvg(run.series, run.spec.unit);
    run.figure.append(caption);
  }

  ui.form.addEventListener('submit', (event) => {
    event.preventDefault();
    if (target !== undefined && !task.busy) void runAll(target);
  });

  async function runAll(marked: Marked): Promise<void> {
    ui.run.disabled = true;
    ui.plots.replaceChildren();
    ui.download.hidden = true;
    const results: StepResult[] = [];
    const runs = chosen().map((spec) => figureFor(spec, planLevels(spec.levels, ui.levels.value)));
    const total = runs.reduce((n, run) => n + run.levels.length, 0);
    let done = 0;
    const failures: string[] = [];
    const started = performance.now();
    const finished = await task.run(marked.name, 'Starting the attacks…', async () => {
      for (const run of runs) {
        for (const [i, level] of run.levels.entries()) {
          const name = ATTACKS[run.spec.name] ?? run.spec.name;
          task.say(
            `Step ${done + 1} of ${total}: ${name} at ${level} ${run.spec.unit}…` +
              remaining(done, total, performance.now() - started),
          );
          task.progress(done, total);
          try {
            const result = await core.send<'attackRead'>({
              op: 'attackRead',
              bytes: marked.bytes.slice(),
              name: marked.name,
              attack: run.spec.name,
              level,
              seed: 1,
              key: marked.key,
              message: marked.message,
              original: { bytes: marked.originalBytes.slice(), name: marked.original.main.name },
              blind: ui.blind.checked,
            });
            results.push({
              attack: run.spec.name,
              level,
              unit: run.spec.unit,
              attacked: { vertices: result.attack.vertices, faces: result.attack.faces },
              informed: readOf(result.informed),
              ...(result.blind !== undefined ? { blind: readOf(result.blind) } : {}),
            });
            const reads = [result.informed, result.blind];
            run.series.forEach((s, k) => {
              const read = reads[k];
              const point = s.points[i];
              if (read === undefined || point === undefined) return;
              point.bitErrors = read.bitErrors ?? 64;
              point.detected = read.detected;
            });
            draw(run);
          } catch (error) {
            // One attack that fails (e.g. a crop that leaves too little) does not stop the rest.
            if (error instanceof Cancelled) throw error;
            failures.push(failure(`${name} at ${level}`, error));
          }
          done++;
          task.progress(done, total);
        }
      }
      return true;
    });
    if (results.length > 0) {
      const record = {
        tool: 'meshmark browser app',
        createdAt: new Date().toISOString(),
        model: marked.name,
        vertices: marked.report.vertices,
        strength: marked.report.strength,
        scheme: marked.report.scheme,
        seed: 1,
        complete: finished === true,
        steps: results,
      };
      const stem = marked.name.replace(/\.marked\.[^.]+$|\.[^.]+$/, '');
      download(
        `${JSON.stringify(record, null, 2)}\n`,
        `${stem}.robustness.json`,
        ui.download,
        'application/json',
        false,
      );
    }
    if (finished) {
      task.say(`Done: ${total} attack${total === 1 ? '' : 's'} run and read back.`);
      if (failures.length > 0) task.showError(`Some steps failed: ${failures.join('; ')}`);
    }
    describePlan();
  }

  return (marked: Marked) => {
    target = marked;
    ui.empty.hidden = true;
    ui.form.hidden = false;
    ui.plots.replaceChildren();
    ui.download.hidden = true;
    ui.levels.value = defaultPlan(marked.seconds, Object.keys(ATTACKS).length);
    void loadSuite().then(describePlan);
  };
}

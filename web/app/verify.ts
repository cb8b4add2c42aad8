// The Verify section: a suspect (and optionally the original) plus the passphrase, the verdict in
// plain words with its figures, the suspect drawn over the original, and the downloadable
// verification report.

import { Box3, Group, Matrix4, MeshStandardMaterial, type Object3D } from 'three';
import type { Similarity } from './align.js';
import { alignInWorker } from './display-client.js';
import type { ExtractReport } from '../lib/index.js';
import { percent, probability } from '../common/numbers.js';
import { CoreClient } from './core-client.js';
import { byId } from './dom.js';
import { download, fileSlot } from './drop.js';
import { modelSet, readBytes, type ModelSet } from './files.js';
import { meshesOf, worldSamples } from './geometry.js';
import { loadModel, type LoadedModel } from './model-load.js';
import { Task } from './task.js';
import { hashedFile, reportHtml, reportName, verificationReport } from './verify-report.js';
import { createViewer } from './viewer.js';
import { chance, verdict } from './words.js';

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
 * The registration transform if the core reports one: 16 numbers, row-major, mapping suspect
 * coordinates onto the original's. Today's core reports only the registration's RMS and overlap.
 */
function transformOf(report: ExtractReport): Matrix4 | undefined {
  const t = (report as { transform?: unknown }).transform;
  if (!Array.isArray(t) || t.length !== 16 || !t.every((x) => typeof x === 'number')) {
    return undefined;
  }
  return new Matrix4().set(...(t as Parameters<Matrix4['set']>));
}

/** `x -> s R x + t` as a three.js matrix. */
function similarityMatrix({ s, r, t }: Similarity): Matrix4 {
  const m = r.map((x) => x * s);
  return new Matrix4().set(
    m[0]!,
    m[1]!,
    m[2]!,
    t[0],
    m[3]!,
    m[4]!,
    m[5]!,
    t[1],
    m[6]!,
    m[7]!,
    m[8]!,
    t[2],
    0,
    0,
    0,
    1,
  );
}

/** The figures under the verdict, as term/definition pairs. */
function figures(report: ExtractReport, expected: string): [string, string][] {
  const rows: [string, string][] = [
    [
      'Read',
      report.evidence === 'informed'
        ? 'against the original (informed)'
        : 'from the suspect alone (blind)',
    ],
    [
      'Message read',
      report.detected
        ? (report.message ?? `payload ${report.payload}`)
        : `none: the bits read (${report.payload}) are noise`,
    ],
    [
      'Bit errors',
      report.bitErrors !== undefined
        ? `${report.bitErrors} of 64 bits differ from “${expected}”` +
          (report.detected ? '' : ' (a model without the mark gets about 32)')
        : 'enter the expected owner text to count them',
    ],
    [
      'Chance that an unmarked model scores this well',
      `${chance(report.pValue)} (p = ${probability(report.pValue)})`,
    ],
    ['Carriers that voted', `${report.carriers} (bits with no vote: ${report.erasedBits})`],
  ];
  const extra = report as { registrationRmsPercent?: number; overlap?: number };
  if (extra.registrationRmsPercent !== undefined) {
    rows.push(['Registration error', `${percent(extra.registrationRmsPercent)} of the diagonal`]);
  }
  if (extra.overlap !== undefined) {
    rows.push(['Overlap with the original', `${Math.round(extra.overlap * 100)} %`]);
  }
  return rows;
}

/** What the rest of the page can do with the Verify section. */
export interface VerifySection {
  /** Puts a suspect (and an original) into the slots, ready to press Verify. */
  use(suspect: ModelSet, original?: ModelSet): void;
}

/** Wires the Verify section. */
export function setupVerify(): VerifySection {
  const ui = {
    form: byId('verify-form', HTMLFormElement),
    drop: byId('verify-drop', HTMLLabelElement),
    file: byId('verify-file', HTMLInputElement),
    fileName: byId('verify-file-name', HTMLSpanElement),
    originalDrop: byId('original-drop', HTMLLabelElement),
    original: byId('original-file', HTMLInputElement),
    originalName: byId('original-file-name', HTMLSpanElement),
    originalClear: byId('original-clear', HTMLButtonElement),
    key: byId('verify-key', HTMLInputElement),
    message: byId('verify-message', HTMLInputElement),
    button: byId('verify-button', HTMLButtonElement),
    verdict: byId('verdict', HTMLDivElement),
    headline: byId('verdict-headline', HTMLParagraphElement),
    detail: byId('verdict-detail', HTMLParagraphElement),
    figures: byId('verdict-figures', HTMLElement),
    reportButton: byId('verify-report-button', HTMLButtonElement),
    reportHtml: byId('verify-report-html', HTMLButtonElement),
    reportLink: byId('verify-report-link', HTMLAnchorElement),
    canvas: byId('verify-canvas', HTMLCanvasElement),
    frame: byId('verify-frame', HTMLButtonElement),
    note: byId('verify-view-note', HTMLElement),
    align: byId('verify-align', HTMLInputElement),
    alignLabel: byId('verify-align-label', HTMLLabelElement),
  };
  const core = new CoreClient();
  const task = new Task(core, {
    status: byId('verify-status', HTMLElement),
    progress: byId('verify-progress', HTMLProgressElement),
    elapsed: byId('verify-elapsed', HTMLElement),
    cancel: byId('verify-cancel', HTMLButtonElement),
    error: byId('verify-error', HTMLElement),
  });
  const viewer = createViewer(ui.canvas, ui.note);
  ui.frame.addEventListener('click', () => viewer?.frame());
  let suspect: ModelSet | undefined;
  let original: ModelSet | undefined;
  let shown: LoadedModel[] = [];
  let makeReport: ((format: 'json' | 'html') => Promise<void>) | undefined;

  function setSuspect(set: ModelSet): void {
    suspect = set;
    ui.fileName.textContent = set.main.name;
    ui.button.disabled = false;
  }
  function setOriginal(set: ModelSet | undefined): void {
    original = set;
    if (set === undefined) ui.original.value = ''; // so picking the same file again fires a change
    ui.originalName.textContent = set?.main.name ?? 'No original';
    ui.originalClear.hidden = set === undefined;
  }

  const pick = (onSet: (set: ModelSet) => void) => (files: File[]) => {
    try {
      onSet(modelSet(files));
      task.showError();
    } catch (error) {
      task.showError(error instanceof Error ? error.message : String(error));
    }
  };
  fileSlot(
    ui.drop,
    ui.file,
    pick((set) => {
      setSuspect(set);
      void overlay();
    }),
  );
  fileSlot(
    ui.originalDrop,
    ui.original,
    pick((set) => {
      setOriginal(set);
      void overlay();
    }),
  );
  ui.originalClear.addEventListener('click', () => {
    setOriginal(undefined);
    void overlay();
  });

  /**
   * Draws the suspect over the original: moved by the core's registration when it reports one,
   * else (while "align" is ticked) by the page's own approximate fit.
   */
  let generation = 0;
  async function overlay(report?: ExtractReport): Promise<void> {
    const mine = ++generation; // a newer call (another file dropped) wins over this one
    for (const model of shown) model.dispose();
    shown = [];
    viewer?.show([]);
    ui.alignLabel.hidden = true;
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
      const fromCore = report !== undefined ? transformOf(report) : undefined;
      let fitted = fromCore;
      let words = 'registered by the check';
      if (fitted === undefined) {
        ui.note.textContent = 'Aligning the suspect onto the original…';
        const fit = await alignInWorker(worldSamples(s.object, 600), worldSamples(o.object, 6000));
        if (mine !== generation) return;
        fitted = similarityMatrix(fit.transform);
        const box = new Box3().setFromObject(o.object);
        const residual = (fit.rms / Math.max(1e-12, box.max.distanceTo(box.min))) * 100;
        words =
          `aligned by this page's approximate fit (residual ${percent(residual)} of the ` +
          'diagonal), since the core does not report the transform its own check found';
      }
      const aligned = fitted;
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
  }
  let placeSuspect: (() => void) | undefined;
  ui.align.addEventListener('change', () => placeSuspect?.());

  ui.form.addEventListener('submit', (event) => {
    event.preventDefault();
    if (suspect !== undefined && !task.busy) void check(suspect, original);
  });

  async function check(file: ModelSet, originalSet: ModelSet | undefined): Promise<void> {
    ui.button.disabled = true;
    ui.verdict.hidden = true;
    ui.reportLink.hidden = true;
    const name = file.main.name;
    // The core does not say which file a parse error is in, so an informed check names both.
    const label =
      originalSet === undefined ? name : `${name} (or the original ${originalSet.main.name})`;
    const key = ui.key.value;
    const expected = ui.message.value;
    const bytes = await readBytes(file.main);
    const originalBytes = originalSet !== undefined ? await readBytes(originalSet.main) : undefined;
    const result = await task.run(label, `Looking for a mark in ${name}…`, () =>
      core.extract(bytes.slice(), name, {
        key,
        message: expected === '' ? undefined : expected,
        original:
          originalSet === undefined || originalBytes === undefined
            ? undefined
            : { bytes: originalBytes.slice(), name: originalSet.main.name },
      }),
    );
    ui.button.disabled = false;
    if (result === undefined) return;
    const { report } = result;
    const words = verdict(report);
    ui.headline.textContent = words.headline;
    ui.detail.textContent = words.detail;
    ui.figures.replaceChildren(
      ...figures(report, expected).flatMap(([term, value]) => {
        const dt = document.createElement('dt');
        dt.textContent = term;
        const dd = document.createElement('dd');
        dd.textContent = value;
        return [dt, dd];
      }),
    );
    ui.verdict.classList.toggle('found', words.found);
    ui.verdict.hidden = false;
    // The headline goes to the live status line too, so a screen reader announces the verdict.
    task.say(`${words.headline} (${name}, checked in ${result.seconds.toFixed(1)} s)`);
    makeReport = async (format) => {
      const { version } = await core.send<'version'>({ op: 'version' });
      const record = verificationReport({
        suspect: await hashedFile(name, bytes),
        original:
          originalSet !== undefined && originalBytes !== undefined
            ? await hashedFile(originalSet.main.name, originalBytes)
            : undefined,
        expectedMessage: expected === '' ? undefined : expected,
        coreVersion: version,
        verdict: words,
        result: report,
      });
      if (format === 'html') {
        download(reportHtml(record), reportName(name, 'html'), ui.reportLink, 'text/html');
      } else {
        download(
          `${JSON.stringify(record, null, 2)}\n`,
          reportName(name),
          ui.reportLink,
          'application/json',
        );
      }
    };
    // The overlay already shows these files; only a registration from the core would change it.
    if (transformOf(report) !== undefined) void overlay(report);
  }

  const offer = (format: 'json' | 'html') => () => {
    void makeReport?.(format).catch((error: unknown) =>
      task.showError(`The report could not be made: ${String(error)}`),
    );
  };
  ui.reportButton.addEventListener('click', offer('json'));
  ui.reportHtml.addEventListener('click', offer('html'));

  return {
    use(suspectSet, originalSet) {
      setSuspect(suspectSet);
      setOriginal(originalSet);
      ui.verdict.hidden = true;
      task.showError();
      void overlay();
      ui.key.focus();
    },
  };
}

// The Mark section: choose a model (or the sample), see it in the viewer, set owner text,
// passphrase and strength, mark it in the worker, download `<stem>.marked.<ext>`, and hand the
// result on to Compare and Robustness.

import type { EmbedReport, MeshFile } from '../lib/index.js';
import { percent, seconds } from '../common/numbers.js';
import { byId } from './dom.js';
import { download, fileSlot } from './drop.js';
import { modelSet, readBytes, siblingsOf, type ModelSet } from './files.js';
import { localBox, vertexCount } from './geometry.js';
import { estimateOnce, sizeVerdict, type SizeVerdict } from './mesh-size.js';
import { loadModel, type LoadedModel } from './model-load.js';
import { DEFAULT_STRENGTH_INDEX, STRENGTHS, strengthWords } from './strength.js';
import { Task } from './task.js';
import { viewElements } from './view.js';
import { createViewer } from './viewer.js';
import { fileSize, markedName } from './words.js';

/** A finished mark: everything Compare and Robustness need. */
export interface Marked {
  /** The model that was marked, with the files dropped alongside it. */
  original: ModelSet;
  originalBytes: Uint8Array;
  /** The marked file and its name. */
  bytes: Uint8Array;
  name: string;
  /** Other files the mark rewrote (a .gltf's buffers), which the marked file refers to. */
  extras: MeshFile[];
  key: string;
  message: string;
  report: EmbedReport;
  seconds: number;
}

/** The sample the page opens with: Spot and its texture (applied through the OBJ's UVs). */
const SAMPLE = [
  { url: './samples/spot.obj', name: 'spot.obj' },
  { url: './samples/spot_texture.png', name: 'spot_texture.png' },
];

/** Wires the Mark section; `onMarked` gets every successful mark. */
export function setupMark(onMarked: (marked: Marked) => void): {
  loadSample(): Promise<void>;
} {
  const ui = {
    form: byId('mark-form', HTMLFormElement),
    drop: byId('mark-drop', HTMLLabelElement),
    file: byId('mark-file', HTMLInputElement),
    fileName: byId('mark-file-name', HTMLSpanElement),
    message: byId('mark-message', HTMLInputElement),
    key: byId('mark-key', HTMLInputElement),
    strength: byId('mark-strength', HTMLInputElement),
    strengthWords: byId('strength-words', HTMLElement),
    strengthHint: byId('strength-hint', HTMLElement),
    strengthValue: byId('strength-value', HTMLOutputElement),
    button: byId('mark-button', HTMLButtonElement),
    report: byId('mark-report', HTMLElement),
    download: byId('mark-download', HTMLAnchorElement),
    toVerify: byId('mark-to-verify', HTMLButtonElement),
    extraDownloads: byId('mark-extra-downloads', HTMLElement),
    warnings: byId('mark-warnings', HTMLElement),
    size: byId('mark-size', HTMLElement),
    ...viewElements(
      'mark',
      '3D view of the model: drag to turn, scroll or + and - to zoom, arrow keys to pan, f to frame',
    ),
  };
  const task = new Task('mark');
  const viewer = createViewer(ui.canvas, ui.note);
  ui.frame.addEventListener('click', () => viewer?.frame());
  let chosen: ModelSet | undefined;
  let shown: LoadedModel | undefined;
  let diagonal: number | undefined;
  let vertices: number | undefined;

  const strength = (): number => STRENGTHS[ui.strength.valueAsNumber] ?? 0.0085;
  const describeStrength = (): void => {
    const words = strengthWords(strength(), diagonal, vertices);
    ui.strengthWords.textContent = words.distortion;
    ui.strengthHint.textContent = words.robustness;
    ui.strength.setAttribute('aria-valuetext', `${strength()} % of the diagonal`);
    ui.strengthValue.textContent = `${strength()} %`;
  };
  ui.strength.max = String(STRENGTHS.length - 1);
  ui.strength.value = String(DEFAULT_STRENGTH_INDEX);
  ui.strength.addEventListener('input', describeStrength);
  describeStrength();

  async function preview(set: ModelSet): Promise<void> {
    shown?.dispose();
    shown = undefined;
    diagonal = undefined;
    vertices = undefined;
    viewer?.show([]);
    ui.note.textContent = `Loading ${set.main.name}…`;
    try {
      const model = await loadModel(set.main.name, await readBytes(set.main), set.resources);
      if (chosen !== set) return model.dispose(); // another file was chosen meanwhile
      shown = model;
      const box = localBox(model.object);
      diagonal = box.max.clone().sub(box.min).length();
      vertices = vertexCount(model.object);
      describeStrength();
      viewer?.show([model.object]);
      ui.note.textContent =
        model.missing.length > 0
          ? `${set.main.name}: shown without ${model.missing.join(', ')} (not dropped)`
          : `${set.main.name}: drag to turn, scroll to zoom.`;
    } catch (error) {
      if (chosen === set) {
        ui.note.textContent = `Cannot show ${set.main.name}: ${error instanceof Error ? error.message : String(error)}`;
      }
    }
    describeStrength();
  }

  const sizeOf = async (set: ModelSet): Promise<SizeVerdict> =>
    sizeVerdict(set.main.name, await estimateOnce(set.main), 'mark');
  /** Says what the file's size means for marking it; false when it must not be marked here. */
  const showSize = (size: SizeVerdict): boolean => {
    if (size.kind === 'refuse') task.showError(size.message);
    ui.size.textContent = size.kind === 'proxy' ? size.message : '';
    ui.size.hidden = size.kind !== 'proxy';
    return size.kind !== 'refuse';
  };

  function choose(set: ModelSet, note = ''): void {
    chosen = set;
    const extra = set.resources.size > 0 ? ` + ${set.resources.size} more` : '';
    ui.fileName.textContent = `${set.main.name}${note}${extra} (${fileSize(set.main.size)})`;
    ui.button.disabled = false;
    ui.report.hidden = true;
    ui.download.hidden = true;
    ui.toVerify.hidden = true;
    task.showError();
    task.say('');
    ui.size.hidden = true;
    // Said as soon as it is known, so nobody waits for a file the core would refuse.
    void sizeOf(set).then((size) => {
      if (chosen === set && !task.busy) showSize(size);
    });
    void preview(set);
  }

  fileSlot(ui.drop, ui.file, (files) => {
    try {
      choose(modelSet(files));
    } catch (error) {
      task.showError(error instanceof Error ? error.message : String(error));
    }
  });

  ui.form.addEventListener('submit', (event) => {
    event.preventDefault();
    if (chosen !== undefined && !task.busy) void mark(chosen);
  });

  async function mark(set: ModelSet): Promise<void> {
    ui.button.disabled = true;
    ui.report.hidden = true;
    ui.warnings.hidden = true;
    ui.download.hidden = true; // a link to an earlier result would look like this one's
    ui.toVerify.hidden = true;
    // Before the bytes are read: a file past the core's limit would fill the page's memory first.
    if (!showSize(await sizeOf(set))) {
      ui.button.disabled = false;
      return;
    }
    const key = ui.key.value;
    const message = ui.message.value;
    const originalBytes = await readBytes(set.main);
    const siblings = await siblingsOf(set);
    const result = await task.run(set.main.name, `Marking ${set.main.name}…`, () =>
      // A copy goes to the worker (transferred); the original bytes stay for Compare/Robustness.
      task.core.embed(
        originalBytes.slice(),
        set.main.name,
        { key, message, strength: strength() },
        siblings,
      ),
    );
    ui.button.disabled = false;
    if (result === undefined) return;
    const { bytes, extra, report, seconds: took } = result;
    byId('r-capacity', HTMLElement).textContent =
      `${report.capacity} carriers in ${report.patches} patches (${report.vertices.toLocaleString('en')} vertices)`;
    byId('r-mrms', HTMLElement).textContent =
      `${percent(report.mrmsPercent)} of the bounding-box diagonal`;
    byId('r-hausdorff', HTMLElement).textContent =
      `${percent(report.hausdorffPercent)} of the diagonal`;
    byId('r-time', HTMLElement).textContent = seconds(took);
    ui.report.hidden = false;
    ui.size.hidden = true; // the core's own report says from here whether a proxy was marked
    // What the core says the user should know (a decoded compression, a weakening quantization).
    const warnings = report.warnings ?? [];
    ui.warnings.textContent = warnings.join(' ');
    ui.warnings.hidden = warnings.length === 0;
    const name = markedName(set.main.name);
    task.say(`Marked ${set.main.name}; ${name} is downloading.`);
    download(bytes, name, ui.download);
    // A .gltf's rewritten buffers download too: the marked .gltf refers to them by these names.
    ui.extraDownloads.replaceChildren();
    for (const file of extra) {
      const link = document.createElement('a');
      link.className = 'download';
      ui.extraDownloads.append(link);
      download(file.bytes, file.name, link);
    }
    ui.toVerify.hidden = false;
    onMarked({
      original: set,
      originalBytes,
      bytes,
      name,
      extras: extra,
      key,
      message,
      report,
      seconds: took,
    });
  }

  return {
    async loadSample() {
      try {
        const files = await Promise.all(
          SAMPLE.map(async ({ url, name }) => {
            const response = await fetch(url);
            if (!response.ok) throw new Error(`HTTP ${response.status}`);
            return new File([await response.blob()], name);
          }),
        );
        if (chosen === undefined) choose(modelSet(files), ', the sample model');
      } catch (error) {
        ui.fileName.textContent = 'No file chosen';
        task.showError(
          `The sample model could not be loaded (${error instanceof Error ? error.message : String(error)}); pick a file instead.`,
        );
      }
    },
  };
}

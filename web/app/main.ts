// The page: wires the Mark and Verify forms to the core worker. Opens with the sample model so
// marking works at once; shows figures, verdicts and readable errors; never sends a byte away.

import { MeshmarkError } from '../lib/index.js';
import { failureText } from '../common/messages.js';
import { percent, seconds } from '../common/numbers.js';
import { CoreClient } from './core-client.js';
import { download, fileSlot } from './drop.js';
import { fileSize, markedName, verdict } from './words.js';

const SAMPLE = { url: './samples/spot.obj', name: 'spot.obj' };

function byId<T extends HTMLElement>(id: string, type: new () => T): T {
  const element = document.getElementById(id);
  if (!(element instanceof type)) throw new Error(`the page lacks #${id}`);
  return element;
}

const core = new CoreClient();

/** Shows `message` in an error box, or hides the box when `message` is undefined. */
function showError(box: HTMLElement, message?: string): void {
  box.textContent = message ?? '';
  box.hidden = message === undefined;
}

function describe(error: unknown): string {
  return error instanceof Error ? error.message : String(error);
}

/** The error line for a failed operation on the file(s) named by `label`. */
function failure(label: string, error: unknown): string {
  return error instanceof MeshmarkError
    ? failureText(label, error)
    : `${label}: ${describe(error)}`;
}

async function readBytes(file: File): Promise<Uint8Array> {
  return new Uint8Array(await file.arrayBuffer());
}

// --- Mark ---------------------------------------------------------------------------------

const mark = {
  form: byId('mark-form', HTMLFormElement),
  drop: byId('mark-drop', HTMLLabelElement),
  file: byId('mark-file', HTMLInputElement),
  fileName: byId('mark-file-name', HTMLSpanElement),
  message: byId('mark-message', HTMLInputElement),
  key: byId('mark-key', HTMLInputElement),
  strength: byId('mark-strength', HTMLInputElement),
  button: byId('mark-button', HTMLButtonElement),
  status: byId('mark-status', HTMLParagraphElement),
  error: byId('mark-error', HTMLParagraphElement),
  report: byId('mark-report', HTMLElement),
  download: byId('mark-download', HTMLAnchorElement),
};
let toMark: File | undefined;

function chooseToMark(file: File, note = ''): void {
  toMark = file;
  mark.fileName.textContent = `${file.name}${note} (${fileSize(file.size)})`;
  mark.button.disabled = false;
  showError(mark.error);
}

fileSlot(mark.drop, mark.file, (file) => chooseToMark(file));

mark.form.addEventListener('submit', (event) => {
  event.preventDefault();
  if (toMark === undefined) return;
  void markFile(toMark);
});

async function markFile(file: File): Promise<void> {
  mark.button.disabled = true;
  mark.report.hidden = true;
  mark.download.hidden = true; // a link to an earlier result would look like this one's
  showError(mark.error);
  mark.status.textContent = `Marking ${file.name}…`;
  try {
    const strength = mark.strength.value === '' ? undefined : mark.strength.valueAsNumber;
    const {
      bytes,
      report,
      seconds: took,
    } = await core.embed(await readBytes(file), file.name, {
      key: mark.key.value,
      message: mark.message.value,
      strength,
    });
    byId('r-capacity', HTMLElement).textContent =
      `${report.capacity} carriers in ${report.patches} patches (${report.vertices.toLocaleString('en')} vertices)`;
    byId('r-mrms', HTMLElement).textContent =
      `${percent(report.mrmsPercent)} of the bounding-box diagonal`;
    byId('r-hausdorff', HTMLElement).textContent =
      `${percent(report.hausdorffPercent)} of the diagonal`;
    byId('r-time', HTMLElement).textContent = seconds(took);
    mark.report.hidden = false;
    mark.status.textContent = `Marked ${file.name}; the marked copy is downloading.`;
    download(bytes, markedName(file.name), mark.download);
  } catch (error) {
    mark.status.textContent = '';
    showError(mark.error, failure(file.name, error));
  } finally {
    mark.button.disabled = false;
  }
}

async function loadSample(): Promise<void> {
  try {
    const response = await fetch(SAMPLE.url);
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const file = new File([await response.blob()], SAMPLE.name);
    if (toMark === undefined) chooseToMark(file, ', the sample model');
  } catch (error) {
    mark.fileName.textContent = 'No file chosen';
    showError(
      mark.error,
      `The sample model could not be loaded (${describe(error)}); pick a file instead.`,
    );
  }
}

// --- Verify -------------------------------------------------------------------------------

const check = {
  form: byId('verify-form', HTMLFormElement),
  drop: byId('verify-drop', HTMLLabelElement),
  file: byId('verify-file', HTMLInputElement),
  fileName: byId('verify-file-name', HTMLSpanElement),
  originalDrop: byId('original-drop', HTMLLabelElement),
  original: byId('original-file', HTMLInputElement),
  originalName: byId('original-file-name', HTMLSpanElement),
  originalClear: byId('original-clear', HTMLButtonElement),
  key: byId('verify-key', HTMLInputElement),
  button: byId('verify-button', HTMLButtonElement),
  status: byId('verify-status', HTMLParagraphElement),
  error: byId('verify-error', HTMLParagraphElement),
  verdict: byId('verdict', HTMLDivElement),
  headline: byId('verdict-headline', HTMLParagraphElement),
  detail: byId('verdict-detail', HTMLParagraphElement),
};
let suspect: File | undefined;
let original: File | undefined;

fileSlot(check.drop, check.file, (file) => {
  suspect = file;
  check.fileName.textContent = file.name;
  check.button.disabled = false;
  showError(check.error);
});
fileSlot(check.originalDrop, check.original, (file) => {
  original = file;
  check.originalName.textContent = file.name;
  check.originalClear.hidden = false;
});
check.originalClear.addEventListener('click', () => {
  original = undefined;
  check.original.value = ''; // so picking the same file again fires a change
  check.originalName.textContent = 'No original';
  check.originalClear.hidden = true;
});

check.form.addEventListener('submit', (event) => {
  event.preventDefault();
  if (suspect === undefined) return;
  void verifyFile(suspect, original);
});

async function verifyFile(file: File, originalFile: File | undefined): Promise<void> {
  check.button.disabled = true;
  check.verdict.hidden = true;
  showError(check.error);
  check.status.textContent = `Looking for a mark in ${file.name}…`;
  // The core does not say which file a parse error is in, so an informed check names both.
  const label =
    originalFile === undefined ? file.name : `${file.name} (or the original ${originalFile.name})`;
  try {
    const { report } = await core.extract(await readBytes(file), file.name, {
      key: check.key.value,
      original:
        originalFile === undefined
          ? undefined
          : { bytes: await readBytes(originalFile), name: originalFile.name },
    });
    const words = verdict(report);
    check.headline.textContent = words.headline;
    check.detail.textContent = words.detail;
    check.verdict.classList.toggle('found', words.found);
    check.verdict.hidden = false;
    check.status.textContent = '';
  } catch (error) {
    check.status.textContent = '';
    showError(check.error, failure(label, error));
  } finally {
    check.button.disabled = false;
  }
}

void loadSample();

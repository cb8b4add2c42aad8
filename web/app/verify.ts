// The Verify section: a suspect (and optionally the original) plus the passphrase, the verdict in
// plain words with its figures, the overlay (overlay.ts), and the downloadable verification report.

import { hashedFile, reportName, reportText, verificationReport } from '../common/report.js';
import type { ExtractReport } from '../lib/index.js';
import { byId } from './dom.js';
import { download, fileSlot } from './drop.js';
import { modelSet, readBytes, siblingsOf, type ModelSet } from './files.js';
import { setupOverlay, transformOf } from './overlay.js';
import { Task } from './task.js';
import { viewElements } from './view.js';
import { figures, verdict } from './words.js';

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
    align: byId('verify-align', HTMLInputElement),
    alignLabel: byId('verify-align-label', HTMLLabelElement),
    ...viewElements(
      'verify',
      '3D overlay of the suspect copy on the original',
      'The suspect appears here.',
    ),
  };
  const task = new Task('verify');
  const { core } = task;
  const draw = setupOverlay(ui);
  const overlay = (report?: ExtractReport) => draw(suspect, original, report);
  let suspect: ModelSet | undefined;
  let original: ModelSet | undefined;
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
    const siblings = {
      suspect: await siblingsOf(file),
      original: originalSet !== undefined ? await siblingsOf(originalSet) : [],
    };
    const result = await task.run(label, `Looking for a mark in ${name}…`, () =>
      core.extract(
        bytes.slice(),
        name,
        {
          key,
          message: expected === '' ? undefined : expected,
          original:
            originalSet === undefined || originalBytes === undefined
              ? undefined
              : { bytes: originalBytes.slice(), name: originalSet.main.name },
        },
        siblings,
      ),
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
        tool: 'meshmark browser app',
        files: {
          suspect: await hashedFile(name, bytes),
          ...(originalSet !== undefined && originalBytes !== undefined
            ? { original: await hashedFile(originalSet.main.name, originalBytes) }
            : {}),
        },
        expectedMessage: expected === '' ? undefined : expected,
        coreVersion: version,
        verdict: words,
        result: report,
      });
      const type = format === 'html' ? 'text/html' : 'application/json';
      download(reportText(record, format), reportName(name, format), ui.reportLink, type);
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

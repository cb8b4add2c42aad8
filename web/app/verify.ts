// The Verify section: a suspect (and optionally the original and a recipients list) plus the
// passphrase, the verdict in plain words with its figures (who leaked the copy, when a list is
// given), the overlay (overlay.ts), and the downloadable verification report.

import {
  hashedFile,
  reportName,
  reportText,
  verificationReport,
  type CheckResult,
} from '../common/report.js';
import type { ExtractReport } from '../lib/index.js';
import { byId } from './dom.js';
import { download, fileSlot } from './drop.js';
import { modelSet, readBytes, siblingsOf, type ModelSet } from './files.js';
import { estimateOnce, sizeVerdict, type SizeVerdict } from './mesh-size.js';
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
    recipientsDrop: byId('recipients-drop', HTMLLabelElement),
    recipientsFile: byId('recipients-file', HTMLInputElement),
    recipientsName: byId('recipients-file-name', HTMLSpanElement),
    recipientsClear: byId('recipients-clear', HTMLButtonElement),
    key: byId('verify-key', HTMLInputElement),
    message: byId('verify-message', HTMLInputElement),
    button: byId('verify-button', HTMLButtonElement),
    size: byId('verify-size', HTMLElement),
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
  /** The recipients list dropped: traced by the worker (CSV or batch manifest text). */
  let recipients: { name: string; bytes: Uint8Array; text: string } | undefined;
  let makeReport: ((format: 'json' | 'html') => Promise<void>) | undefined;

  /** What the sizes of a suspect and its original (either may be missing) mean for a check. */
  async function sizesOf(
    suspectSet: ModelSet | undefined,
    originalSet: ModelSet | undefined,
  ): Promise<SizeVerdict[]> {
    const [suspectSize, originalSize] = await Promise.all(
      [suspectSet, originalSet].map((set) => (set ? estimateOnce(set.main) : undefined)),
    );
    const sizes: SizeVerdict[] = [];
    if (suspectSet !== undefined) {
      const use = originalSet === undefined ? 'blind' : 'check';
      sizes.push(sizeVerdict(suspectSet.main.name, suspectSize, use));
    }
    if (originalSet !== undefined) {
      sizes.push(sizeVerdict(originalSet.main.name, originalSize, 'check'));
    }
    return sizes;
  }
  /** Whether the error box shows a refusal for size, which a smaller choice takes back. */
  let sizeRefused = false;
  /** Shows the refusals and notices of `sizes`; false when the check must not start. */
  function showSizes(sizes: SizeVerdict[]): boolean {
    const words = (kind: 'refuse' | 'proxy') =>
      sizes.flatMap((size) => (size.kind === kind ? [size.message] : []));
    const refused = words('refuse');
    if (refused.length > 0) task.showError(refused.join(' '));
    else if (sizeRefused) task.showError();
    sizeRefused = refused.length > 0;
    const notices = words('proxy');
    ui.size.textContent = notices.join(' ');
    ui.size.hidden = notices.length === 0;
    return refused.length === 0;
  }
  /** Re-judges the sizes when a slot changes, unless another change or a check came first. */
  function judgeSizes(): void {
    const [suspectSet, originalSet] = [suspect, original];
    void sizesOf(suspectSet, originalSet).then((sizes) => {
      if (suspect === suspectSet && original === originalSet && !task.busy) showSizes(sizes);
    });
  }

  function setSuspect(set: ModelSet): void {
    suspect = set;
    ui.fileName.textContent = set.main.name;
    ui.button.disabled = false;
    judgeSizes();
  }
  function setOriginal(set: ModelSet | undefined): void {
    original = set;
    if (set === undefined) ui.original.value = ''; // so picking the same file again fires a change
    ui.originalName.textContent = set?.main.name ?? 'No original';
    ui.originalClear.hidden = set === undefined;
    judgeSizes();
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

  function setRecipients(list: typeof recipients): void {
    recipients = list;
    if (list === undefined) ui.recipientsFile.value = '';
    ui.recipientsName.textContent = list?.name ?? 'No recipients list';
    ui.recipientsClear.hidden = list === undefined;
  }
  fileSlot(ui.recipientsDrop, ui.recipientsFile, (files) => {
    const file = files[0]!;
    void readBytes(file).then(
      (bytes) => {
        try {
          const text = new TextDecoder('utf-8', { fatal: true }).decode(bytes);
          setRecipients({ name: file.name, bytes, text });
          task.showError();
        } catch {
          task.showError(`${file.name} is not UTF-8 text: save the recipients list as UTF-8.`);
        }
      },
      (error: unknown) => task.showError(`${file.name} could not be read: ${String(error)}`),
    );
  });
  ui.recipientsClear.addEventListener('click', () => setRecipients(undefined));

  ui.form.addEventListener('submit', (event) => {
    event.preventDefault();
    if (suspect !== undefined && !task.busy) void check(suspect, original);
  });

  async function check(file: ModelSet, originalSet: ModelSet | undefined): Promise<void> {
    ui.button.disabled = true;
    ui.verdict.hidden = true;
    ui.reportLink.hidden = true;
    // Before the bytes are read: a file past the core's limit would fill the page's memory first.
    if (!showSizes(await sizesOf(file, originalSet))) {
      ui.button.disabled = false;
      return;
    }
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
    const list = recipients;
    const doing =
      list === undefined
        ? `Looking for a mark in ${name}…`
        : `Looking for a mark in ${name} and tracing ${list.name}…`;
    const result = await task.run(
      list === undefined ? label : `${label} (or ${list.name})`,
      doing,
      () =>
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
          list?.text,
        ),
    );
    ui.button.disabled = false;
    if (result === undefined) return;
    const report: CheckResult =
      result.trace === undefined ? result.report : { ...result.report, trace: result.trace };
    const words = verdict(report, expected === '' ? undefined : expected);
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
          ...(list !== undefined && report.trace !== undefined
            ? { recipients: await hashedFile(list.name, list.bytes) }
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

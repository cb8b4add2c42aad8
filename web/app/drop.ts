// File pickers that also accept dropped files: wraps an <input type=file> in its labelled drop
// zone and reports every chosen File, and saves bytes as a download without any server.

/** Makes `zone` (which contains `input`) accept picked or dropped files. */
export function fileSlot(
  zone: HTMLElement,
  input: HTMLInputElement,
  onFiles: (files: File[]) => void,
): void {
  input.addEventListener('change', () => {
    const files = [...(input.files ?? [])];
    if (files.length > 0) onFiles(files);
  });
  zone.addEventListener('dragover', (event) => {
    event.preventDefault();
    zone.classList.add('over');
  });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (event) => {
    event.preventDefault();
    zone.classList.remove('over');
    const files = [...(event.dataTransfer?.files ?? [])];
    if (files.length > 0) onFiles(files);
  });
}

/**
 * Stops a file dropped beside the drop zones from replacing the page (the browser's default is
 * to open it, which would lose the work on the page).
 */
export function guardPageDrops(): void {
  for (const type of ['dragover', 'drop'] as const) {
    window.addEventListener(type, (event) => event.preventDefault());
  }
}

/**
 * Offers `data` as a download named `name` through `link`, which stays visible to save it again.
 * `click` false only prepares the link.
 */
export function download(
  data: Uint8Array | string,
  name: string,
  link: HTMLAnchorElement,
  type = 'application/octet-stream',
  click = true,
): void {
  if (link.href.startsWith('blob:')) URL.revokeObjectURL(link.href);
  const part = typeof data === 'string' ? data : (data as Uint8Array<ArrayBuffer>);
  link.href = URL.createObjectURL(new Blob([part], { type }));
  link.download = name;
  link.textContent = `Download ${name}`;
  link.hidden = false;
  if (click) link.click();
}

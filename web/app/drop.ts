// File pickers that also accept a dropped file: wraps an <input type=file> in its labelled drop
// zone and reports the chosen File, and saves bytes as a download without any server.

/** Makes `zone` (which contains `input`) accept a picked or dropped file. */
export function fileSlot(
  zone: HTMLElement,
  input: HTMLInputElement,
  onFile: (file: File) => void,
): void {
  input.addEventListener('change', () => {
    const file = input.files?.[0];
    if (file !== undefined) onFile(file);
  });
  zone.addEventListener('dragover', (event) => {
    event.preventDefault();
    zone.classList.add('over');
  });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (event) => {
    event.preventDefault();
    zone.classList.remove('over');
    const file = event.dataTransfer?.files[0];
    if (file !== undefined) onFile(file);
  });
}

/** Offers `bytes` as a download named `name` through `link`, which stays visible to save it again. */
export function download(bytes: Uint8Array, name: string, link: HTMLAnchorElement): void {
  if (link.href.startsWith('blob:')) URL.revokeObjectURL(link.href);
  const blob = new Blob([bytes as Uint8Array<ArrayBuffer>], { type: 'application/octet-stream' });
  link.href = URL.createObjectURL(blob);
  link.download = name;
  link.textContent = `Download ${name}`;
  link.hidden = false;
  link.click();
}

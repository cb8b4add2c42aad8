// Registers the service worker (public/sw.js) that keeps the built app usable offline once it has
// been loaded. Only in the built app: the dev server's modules change on every edit.

/** Registers ./sw.js relative to the page, so the app works from any folder of any static host. */
export function registerOffline(): void {
  if (!import.meta.env.PROD || !('serviceWorker' in navigator)) return;
  navigator.serviceWorker.register('./sw.js').catch(() => {
    // Offline use is a convenience: without it (e.g. file:// or a private window) all else works.
  });
}

// The offline cache of the built app: on install it stores every file of the build (listed in
// precache.json, written by vite.config.ts), then answers same-origin GETs from the network when
// it can (so an update shows at once) and from the cache when offline. Other origins: untouched.

const CACHE = 'meshmark';

self.addEventListener('install', (event) => {
  event.waitUntil(
    (async () => {
      const list = await (await fetch('./precache.json', { cache: 'no-store' })).json();
      const cache = await caches.open(CACHE);
      const urls = ['./', ...list.map((file) => `./${file}`)];
      await cache.addAll(urls);
      // Drop what earlier builds cached (their file names carry other hashes).
      const keep = new Set(urls.map((url) => new URL(url, self.location.href).href));
      for (const request of await cache.keys()) {
        if (!keep.has(request.url)) await cache.delete(request);
      }
      await self.skipWaiting();
    })(),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(self.clients.claim());
});

self.addEventListener('fetch', (event) => {
  const request = event.request;
  if (request.method !== 'GET' || new URL(request.url).origin !== self.location.origin) return;
  event.respondWith(
    (async () => {
      try {
        const response = await fetch(request);
        if (response.ok) {
          const cache = await caches.open(CACHE);
          await cache.put(request, response.clone());
        }
        return response;
      } catch (error) {
        // ignoreVary: module scripts are requested with an Origin header, the precache was not.
        const cached = await caches.match(request, { ignoreSearch: true, ignoreVary: true });
        if (cached !== undefined) return cached;
        throw error;
      }
    })(),
  );
});

// The files a test copied beside the library page (servePage in tests/helpers/test-page.ts),
// fetched from the page's own origin.

/** The bytes of `name`, served beside the page. */
export async function served(name: string): Promise<Uint8Array> {
  return new Uint8Array(await (await fetch(`./${name}`)).arrayBuffer());
}

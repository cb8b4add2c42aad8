// Sets of dropped files: picks the model among them (a .gltf travels with its .bin and textures,
// an .obj with its .mtl and images) and keeps the rest as resources named as the model refers to them.

/** A file held in memory, as the core and the viewer take it. */
export interface NamedBytes {
  name: string;
  bytes: Uint8Array;
}

/** One model to work on: the file the core reads, plus what it refers to (textures, buffers). */
export interface ModelSet {
  main: File;
  /** Every other dropped file, by its base name (what a .gltf or .mtl refers to). */
  resources: Map<string, File>;
}

/** Extensions of files that are a model by themselves, best first when several are dropped. */
export const MODEL_EXTENSIONS = [
  'gltf',
  'glb',
  'obj',
  'ply',
  'off',
  'stl',
  '3mf',
  'fbx',
  'usdz',
  'usda',
  'usdc',
  'usd',
  'dae',
  '3ds',
  'amf',
] as const;
/** One of {@link MODEL_EXTENSIONS}. */
export type ModelExtension = (typeof MODEL_EXTENSIONS)[number];

/** What the file pickers accept: models plus the files they can refer to. */
export const ACCEPT = [...MODEL_EXTENSIONS, 'mtl', 'bin', 'png', 'jpg', 'jpeg', 'webp', 'ktx2']
  .map((ext) => `.${ext}`)
  .join(',');

/** The lower-case extension of a file name, without the dot ("" when there is none). */
export function extensionOf(name: string): string {
  const dot = name.lastIndexOf('.');
  return dot > 0 ? name.slice(dot + 1).toLowerCase() : '';
}

/** The model format of `name`, or undefined when it is not a model file. */
export function modelExtension(name: string): ModelExtension | undefined {
  const ext = extensionOf(name);
  return (MODEL_EXTENSIONS as readonly string[]).includes(ext)
    ? (ext as ModelExtension)
    : undefined;
}

/** The last path segment: a .gltf may refer to "textures/a.png", the dropped file is "a.png". */
export function baseName(path: string): string {
  const clean = decodeURIComponent(path.split(/[?#]/)[0] ?? path);
  return clean.slice(clean.lastIndexOf('/') + 1);
}

/**
 * Groups dropped or picked files into a {@link ModelSet}; throws an Error in plain words when none
 * of them is a model.
 */
export function modelSet(files: readonly File[]): ModelSet {
  let main: File | undefined;
  for (const ext of MODEL_EXTENSIONS) {
    main = files.find((file) => extensionOf(file.name) === ext);
    if (main !== undefined) break;
  }
  if (main === undefined) {
    const names = files.map((file) => file.name).join(', ');
    throw new Error(
      `${names || 'nothing'}: not a model file; meshmark reads ${MODEL_EXTENSIONS.map((e) => `.${e}`).join(', ')}`,
    );
  }
  const resources = new Map<string, File>();
  for (const file of files) if (file !== main) resources.set(baseName(file.name), file);
  return { main, resources };
}

/** The dropped files a model's core reading needs besides itself: a .gltf's .bin buffers. */
export async function siblingsOf(set: ModelSet): Promise<NamedBytes[]> {
  if (extensionOf(set.main.name) !== 'gltf') return [];
  const buffers = [...set.resources].filter(([name]) => extensionOf(name) === 'bin');
  return Promise.all(buffers.map(async ([name, file]) => ({ name, bytes: await readBytes(file) })));
}

/** Reads a file into memory. */
export async function readBytes(file: File): Promise<Uint8Array> {
  return new Uint8Array(await file.arrayBuffer());
}

// Turns model files into three.js objects for display only (the core reads the files itself):
// plain OBJ, PLY, STL and OFF through the display worker; OBJ with its MTL and textures, and
// glTF/GLB with its buffers and textures, here with three's loaders. Resources are served to the
// loaders as blob: URLs of the dropped files, never fetched from anywhere.

import {
  BufferGeometry,
  DoubleSide,
  LoadingManager,
  Mesh,
  MeshStandardMaterial,
  Object3D,
  SRGBColorSpace,
  TextureLoader,
  type Material,
} from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { MTLLoader } from 'three/examples/jsm/loaders/MTLLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { baseName, extensionOf, modelExtension } from './files.js';
import { ensureNormals, finitePositions, meshesOf } from './geometry.js';
import { parseInWorker, parsesInWorker } from './display-client.js';

/** A model ready to show, and what could not be loaded with it. */
export interface LoadedModel {
  object: Object3D;
  /** Referenced files that were not dropped (textures, .mtl, .bin). */
  missing: string[];
  /** Frees the GPU buffers and the blob: URLs of the resources. */
  dispose(): void;
}

const IMAGE = new Set(['png', 'jpg', 'jpeg', 'webp']);

/** The material for formats without their own: neutral, lit from both sides. */
export function plainMaterial(): MeshStandardMaterial {
  return new MeshStandardMaterial({
    color: 0xb9bec9,
    roughness: 0.55,
    metalness: 0.05,
    side: DoubleSide,
  });
}

/**
 * Builds a displayable object from a model file and the files dropped with it. Throws an Error
 * in words when the file cannot be shown.
 */
export async function loadModel(
  name: string,
  bytes: Uint8Array,
  resources: ReadonlyMap<string, Blob>,
): Promise<LoadedModel> {
  const urls = new Map<string, string>();
  const missing = new Set<string>();
  const manager = new LoadingManager();
  // Textures of an .mtl (or a lone image) load after the model is built; the model is handed
  // out once they are in, or the first frame would show it untextured (black) until a redraw.
  let started = false;
  const loaded = new Promise<void>((resolve) => {
    manager.onStart = () => (started = true);
    manager.onLoad = () => resolve();
  });
  manager.setURLModifier((url) => {
    if (url.startsWith('blob:') || url.startsWith('data:')) return url;
    const key = baseName(url);
    const file = resources.get(key);
    if (file === undefined) {
      missing.add(key);
      return 'data:,'; // a missing texture must not turn into a request to the server
    }
    let blobUrl = urls.get(key);
    if (blobUrl === undefined) {
      blobUrl = URL.createObjectURL(file);
      urls.set(key, blobUrl);
    }
    return blobUrl;
  });
  let object: Object3D;
  try {
    object = await build(name, bytes, resources, manager);
  } catch (error) {
    for (const url of urls.values()) URL.revokeObjectURL(url);
    // A .gltf whose .bin was not dropped fails inside the loader; say what is missing instead.
    if (missing.size > 0) {
      throw new Error(`it needs ${[...missing].join(', ')}: drop it together with ${name}`, {
        cause: error,
      });
    }
    throw error;
  }
  if (started) await Promise.race([loaded, new Promise((r) => setTimeout(r, 10_000))]);
  if (!finitePositions(object)) throw new Error('some positions are not numbers');
  let triangles = 0;
  for (const mesh of meshesOf(object)) {
    ensureNormals(mesh.geometry);
    triangles += mesh.geometry.index?.count ?? mesh.geometry.getAttribute('position').count;
  }
  if (triangles === 0) throw new Error('there are no triangles to show');
  return {
    object,
    missing: [...missing],
    dispose() {
      object.traverse((node) => {
        if (node instanceof Mesh) {
          (node.geometry as BufferGeometry).dispose();
          const materials: Material[] = Array.isArray(node.material)
            ? node.material
            : [node.material];
          for (const material of materials) material.dispose();
        }
      });
      for (const url of urls.values()) URL.revokeObjectURL(url);
    },
  };
}

function arrayBuffer(bytes: Uint8Array): ArrayBuffer {
  return bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength) as ArrayBuffer;
}

function meshOf(geometry: BufferGeometry): Mesh {
  const material = plainMaterial();
  if (geometry.hasAttribute('color')) material.vertexColors = true;
  return new Mesh(geometry, material);
}

async function build(
  name: string,
  bytes: Uint8Array,
  resources: ReadonlyMap<string, Blob>,
  manager: LoadingManager,
): Promise<Object3D> {
  const hasMaterials = [...resources.keys()].some((key) =>
    ['mtl', ...IMAGE].includes(extensionOf(key)),
  );
  // Plain meshes are read off the main thread; an OBJ with an .mtl or texture needs three's
  // OBJLoader (materials, UVs), which runs here.
  if (parsesInWorker(name) && !(modelExtension(name) === 'obj' && hasMaterials)) {
    return meshOf(await parseInWorker(name, bytes));
  }
  switch (modelExtension(name)) {
    case 'glb':
    case 'gltf': {
      const data =
        extensionOf(name) === 'glb' ? arrayBuffer(bytes) : new TextDecoder().decode(bytes);
      const gltf = await new GLTFLoader(manager).parseAsync(data, '');
      return gltf.scene;
    }
    case 'obj':
      return buildObj(new TextDecoder().decode(bytes), resources, manager);
    case '3mf': {
      // three's 3MF loader applies build and component transforms as the core does.
      const { ThreeMFLoader } = await import('three/examples/jsm/loaders/3MFLoader.js');
      return new ThreeMFLoader(manager).parse(arrayBuffer(bytes));
    }
    case 'fbx':
    case 'usdz':
    case 'usda':
    case 'usdc':
    case 'usd':
    case 'dae':
    case '3ds':
    case 'amf': {
      // The library's reader (the one the core's input comes from): every mesh in world space,
      // as a PLY or OBJ the display worker shows; materials and textures are not shown.
      const { readForeign } = await import('../lib/index.js');
      const { file } = await readForeign({ bytes, name });
      return meshOf(await parseInWorker(file.name, file.bytes));
    }
    default:
      throw new Error('not a model file the viewer knows');
  }
}

async function buildObj(
  text: string,
  resources: ReadonlyMap<string, Blob>,
  manager: LoadingManager,
): Promise<Object3D> {
  const loader = new OBJLoader(manager);
  const mtlName = /^mtllib\s+(.+)$/m.exec(text)?.[1]?.trim();
  const mtl =
    (mtlName !== undefined ? resources.get(baseName(mtlName)) : undefined) ??
    [...resources].find(([key]) => extensionOf(key) === 'mtl')?.[1];
  if (mtl !== undefined) {
    const materials = new MTLLoader(manager).parse(await mtl.text(), '');
    materials.preload();
    loader.setMaterials(materials);
  }
  const group = loader.parse(text);
  if (!/^vn\s/m.test(text)) {
    // Without vn lines OBJLoader writes flat face normals; drop them for smooth ones.
    for (const mesh of meshesOf(group)) mesh.geometry.deleteAttribute('normal');
  }
  if (mtl !== undefined) return group;
  // No .mtl: the plain material, and a single dropped image as its texture when the OBJ has UVs.
  const image = [...resources].find(([key]) => IMAGE.has(extensionOf(key)))?.[0];
  for (const mesh of meshesOf(group)) {
    const material = plainMaterial();
    if (image !== undefined && mesh.geometry.hasAttribute('uv')) {
      const texture = new TextureLoader(manager).load(image);
      texture.colorSpace = SRGBColorSpace;
      material.map = texture;
      material.color.set(0xffffff);
    }
    mesh.material = material;
  }
  return group;
}

// examples/viewer: meshmark in a three.js page. Loads a model (the Spot sample, or a picked .obj
// or .glb) into a scene, marks its file with embedFile, shows the marked copy in place of the
// original, verifies it with extractFile (blind and against the original) and offers a download.

import { embedFile, extractFile } from 'meshmark';
import {
  Box3,
  Color,
  DirectionalLight,
  HemisphereLight,
  Mesh,
  MeshStandardMaterial,
  Object3D,
  PerspectiveCamera,
  Scene,
  Sphere,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OBJLoader } from 'three/examples/jsm/loaders/OBJLoader.js';
import { toCreasedNormals } from 'three/examples/jsm/utils/BufferGeometryUtils.js';

// `new URL(literal, import.meta.url)` makes Vite copy the sample into the build.
const SAMPLE = new URL('../../public/samples/spot.obj', import.meta.url);

const byId = <T extends HTMLElement>(id: string): T => document.getElementById(id) as T;
const form = byId<HTMLFormElement>('controls');
const fileInput = byId<HTMLInputElement>('file');
const markButton = byId<HTMLButtonElement>('mark');
const download = byId<HTMLAnchorElement>('download');
const status = byId<HTMLParagraphElement>('status');
const canvas = byId<HTMLCanvasElement>('view');

// ---- The scene: one model, lit, orbitable, framed to fit --------------------------------------
const renderer = new WebGLRenderer({ canvas, antialias: true });
const camera = new PerspectiveCamera(35, 1, 0.01, 1000);
const controls = new OrbitControls(camera, canvas);
const scene = new Scene();
scene.background = new Color(0xeeeeee);
scene.add(new HemisphereLight(0xffffff, 0x606878, 1.6));
const sun = new DirectionalLight(0xffffff, 1.8);
sun.position.set(1, 2, 1);
scene.add(sun);
let shown: Object3D | undefined;

function render(): void {
  const { clientWidth: w, clientHeight: h } = canvas;
  if (canvas.width !== w || canvas.height !== h) {
    renderer.setSize(w, h, false);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
  renderer.render(scene, camera);
}
controls.addEventListener('change', render);
new ResizeObserver(render).observe(canvas);

/** Puts `model` in the scene in place of the last one; `frame` re-aims the camera at it. */
function show(model: Object3D, frame: boolean): void {
  if (shown !== undefined) scene.remove(shown);
  scene.add(model);
  shown = model;
  if (frame) {
    const sphere = new Box3().setFromObject(model).getBoundingSphere(new Sphere());
    controls.target.copy(sphere.center);
    // A three-quarter view from slightly above shows the shape better than a flat front view.
    camera.position
      .set(1, 0.45, -0.8)
      .setLength(sphere.radius * 3.2)
      .add(sphere.center);
    camera.near = sphere.radius / 100;
    camera.far = sphere.radius * 100;
    controls.update();
  }
  render();
}

/** A three.js object for a mesh file, parsed with three's own loaders. */
async function parse(bytes: Uint8Array, name: string): Promise<Object3D> {
  if (name.toLowerCase().endsWith('.glb')) {
    const buffer = bytes.slice().buffer; // the loader wants an ArrayBuffer of exactly the file
    return (await new GLTFLoader().parseAsync(buffer, '')).scene;
  }
  const object = new OBJLoader().parse(new TextDecoder().decode(bytes));
  // OBJLoader's default material is flat grey Phong; a standard material reads the shape better.
  const material = new MeshStandardMaterial({ color: 0xd9c8b4, roughness: 0.7 });
  object.traverse((node) => {
    if (node instanceof Mesh) {
      // An OBJ without normals: smooth across edges under 60°, so the model is not faceted.
      if (!node.geometry.hasAttribute('normal'))
        node.geometry = toCreasedNormals(node.geometry, Math.PI / 3);
      node.material = material;
    }
  });
  return object;
}

// ---- Loading, marking, verifying ---------------------------------------------------------------
let original: { bytes: Uint8Array; name: string } | undefined;

async function load(bytes: Uint8Array, name: string): Promise<void> {
  original = { bytes, name };
  show(await parse(bytes, name), true);
  download.hidden = true;
  markButton.disabled = false;
  status.textContent = `${name}: ${(bytes.length / 1024).toFixed(0)} KiB. Enter a message and mark it.`;
  document.body.dataset.state = 'loaded';
}

async function markAndVerify(): Promise<void> {
  if (original === undefined) return;
  const key = byId<HTMLInputElement>('key').value;
  const message = byId<HTMLInputElement>('message').value;
  const { name } = original;
  markButton.disabled = true;
  status.textContent = 'Marking…';

  // ── three.js-level API goes here ──────────────────────────────────────────────────────────
  // web/lib/three.ts is adding embedGeometry(geometry | object3D, { key, message, strength? })
  // (a new geometry) and verifyScene(...). With it this block becomes roughly
  //   const marked = embedGeometry(shown, { key, message }); show(marked, false);
  //   const found = await verifyScene(marked, { key });
  // and needs no file round trip. Until it lands, the file-level API marks the file's bytes and
  // the marked file is parsed again for display.
  const t0 = performance.now();
  const { bytes, report } = await embedFile(original.bytes, name, { key, message });
  show(await parse(bytes, name), false);
  status.textContent = 'Verifying…';
  const blind = await extractFile(bytes, name, { key });
  const informed = await extractFile(bytes, name, { key, original });
  // ──────────────────────────────────────────────────────────────────────────────────────────

  const seconds = (performance.now() - t0) / 1000;
  const verdict = (r: typeof blind): string =>
    r.detected
      ? `found "${r.message ?? r.payload}" (p = ${r.pValue.toExponential(1)})`
      : 'not found';
  status.textContent =
    `Marked ${report.vertices} vertices, RMS displacement ${report.mrmsPercent.toFixed(4)} % of ` +
    `the diagonal, in ${seconds.toFixed(1)} s. Blind: ${verdict(blind)}. ` +
    `Against the original: ${verdict(informed)}.`;
  document.body.dataset.state = blind.detected && informed.detected ? 'verified' : 'not-found';

  const dot = name.lastIndexOf('.');
  URL.revokeObjectURL(download.href);
  download.href = URL.createObjectURL(new Blob([bytes.slice()]));
  download.download = `${name.slice(0, dot)}.marked${name.slice(dot)}`;
  download.hidden = false;
  markButton.disabled = false;
}

function fail(error: unknown): void {
  // MeshmarkError messages name the problem in words (bad file, message too long, ...).
  status.textContent = `Error: ${error instanceof Error ? error.message : String(error)}`;
  document.body.dataset.state = 'error';
  markButton.disabled = original === undefined;
}

form.addEventListener('submit', (event) => {
  event.preventDefault();
  markAndVerify().catch(fail);
});
fileInput.addEventListener('change', () => {
  const file = fileInput.files?.[0];
  if (file !== undefined) {
    file
      .arrayBuffer()
      .then((buffer) => load(new Uint8Array(buffer), file.name))
      .catch(fail);
  }
});

fetch(SAMPLE)
  .then((response) => response.arrayBuffer())
  .then((buffer) => load(new Uint8Array(buffer), 'spot.obj'))
  .catch(fail);

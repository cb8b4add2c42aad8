// The three.js viewer: one canvas, orbit and zoom (OrbitControls), frame-to-fit, rendering only
// when something changed. It shows one scene, or two for comparisons: side by side (one camera,
// two halves) or as a swipe (the left part of the frame from one scene, the rest from the other).

import {
  Box3,
  DirectionalLight,
  HemisphereLight,
  Mesh,
  Object3D,
  PerspectiveCamera,
  Scene,
  Sphere,
  Vector3,
  WebGLRenderer,
} from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

/** How two scenes share the canvas; `at` is the swipe position, 0 (left edge) to 1. */
export type Layout = { kind: 'single' } | { kind: 'side' } | { kind: 'swipe'; at: number };

function litScene(): { scene: Scene; light: DirectionalLight } {
  const scene = new Scene();
  scene.add(new HemisphereLight(0xffffff, 0x606878, 1.6));
  const light = new DirectionalLight(0xffffff, 1.8);
  scene.add(light);
  return { scene, light };
}

/** A 3D view on a canvas. Construction throws when the browser has no WebGL. */
export class Viewer {
  private readonly renderer: WebGLRenderer;
  private readonly camera = new PerspectiveCamera(35, 1, 0.01, 1000);
  private readonly controls: OrbitControls;
  private readonly views = [litScene(), litScene()];
  private content: Object3D[][] = [[], []];
  private layout: Layout = { kind: 'single' };
  private scheduled = false;
  private readonly resize: ResizeObserver;

  constructor(private readonly canvas: HTMLCanvasElement) {
    // preserveDrawingBuffer: the page can be screenshotted and its pixels read (the tests do).
    this.renderer = new WebGLRenderer({
      canvas,
      antialias: true,
      alpha: true,
      preserveDrawingBuffer: true,
    });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
    this.renderer.setScissorTest(true);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.listenToKeyEvents(canvas); // arrow keys pan when the canvas has focus
    canvas.addEventListener('keydown', (event) => this.key(event));
    this.controls.addEventListener('change', () => this.render());
    // A three-quarter view from slightly above shows shape better than a flat front view.
    this.camera.position.set(1, 0.45, -0.8);
    this.resize = new ResizeObserver(() => this.render());
    this.resize.observe(canvas);
  }

  /** Shows `left` (and, for comparisons, `right`); `frame` points the camera at them. */
  show(left: Object3D[], right: Object3D[] = [], frame = true): void {
    this.views.forEach(({ scene }, i) => {
      for (const object of this.content[i] ?? []) scene.remove(object);
    });
    this.content = [left, right];
    this.views.forEach(({ scene }, i) => {
      for (const object of this.content[i] ?? []) scene.add(object);
    });
    if (frame) this.frame();
    else this.render();
  }

  /** Chooses how the two scenes share the canvas. */
  setLayout(layout: Layout): void {
    this.layout = layout;
    this.render();
  }

  /** Points the camera at everything shown, from the current direction, so it all fits. */
  frame(): void {
    const box = new Box3();
    // Vertex by vertex where affordable: a rotated object's bounding box, turned, overstates its
    // size (the registered suspect would look small).
    let vertices = 0;
    for (const object of this.content.flat()) {
      object.traverse((node) => {
        if (node instanceof Mesh) vertices += node.geometry.getAttribute('position').count;
      });
    }
    for (const object of this.content.flat()) box.expandByObject(object, vertices < 200_000);
    if (box.isEmpty()) {
      this.render();
      return;
    }
    const sphere = box.getBoundingSphere(new Sphere());
    const radius = Math.max(sphere.radius, 1e-9);
    const distance = (radius / Math.sin(((this.camera.fov / 2) * Math.PI) / 180)) * 1.05;
    const direction = new Vector3().subVectors(this.camera.position, this.controls.target);
    if (direction.lengthSq() === 0) direction.set(0.4, 0.3, 1);
    direction.normalize();
    this.controls.target.copy(sphere.center);
    this.camera.position.copy(sphere.center).addScaledVector(direction, distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 100;
    this.controls.minDistance = radius / 50;
    this.controls.maxDistance = distance * 20;
    this.controls.update(); // fires 'change', which renders
    this.render();
  }

  /** + and - zoom, f frames (OrbitControls has keys for panning only). */
  private key(event: KeyboardEvent): void {
    const zoom = event.key === '+' || event.key === '=' ? 0.8 : event.key === '-' ? 1.25 : 0;
    if (event.key === 'f') this.frame();
    else if (zoom !== 0) {
      const offset = this.camera.position.clone().sub(this.controls.target).multiplyScalar(zoom);
      this.camera.position.copy(this.controls.target).add(offset);
      this.controls.update();
    } else return;
    event.preventDefault();
  }

  /** Asks for a frame; several requests before the next animation frame draw once. */
  render(): void {
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => {
      this.scheduled = false;
      this.draw();
    });
  }

  private draw(): void {
    const width = this.canvas.clientWidth;
    const height = this.canvas.clientHeight;
    if (width === 0 || height === 0) return; // hidden: drawn again when shown (ResizeObserver)
    this.renderer.setSize(width, height, false);
    for (const { light } of this.views) light.position.copy(this.camera.position);
    const [first, second] = this.views;
    if (first === undefined || second === undefined) return;
    const layout = this.content[1]?.length ? this.layout : ({ kind: 'single' } as Layout);
    if (layout.kind === 'side') {
      const half = Math.floor(width / 2);
      this.camera.aspect = half / height;
      this.camera.updateProjectionMatrix();
      this.part(first.scene, 0, half, height, 0, half);
      this.part(second.scene, half, width - half, height, half, width - half);
      return;
    }
    this.camera.aspect = width / height;
    this.camera.updateProjectionMatrix();
    if (layout.kind === 'single') {
      this.part(first.scene, 0, width, height, 0, width);
      return;
    }
    const cut = Math.round(width * Math.min(1, Math.max(0, layout.at)));
    this.part(first.scene, 0, width, height, 0, cut);
    this.part(second.scene, 0, width, height, cut, width - cut);
  }

  /** Renders `scene` into the viewport [x, x+w) clipped to the scissor [sx, sx+sw). */
  private part(scene: Scene, x: number, w: number, h: number, sx: number, sw: number): void {
    if (sw <= 0) return;
    this.renderer.setViewport(x, 0, w, h);
    this.renderer.setScissor(sx, 0, sw, h);
    this.renderer.render(scene, this.camera);
  }

  /** Releases the WebGL context and the listeners. */
  dispose(): void {
    this.resize.disconnect();
    this.controls.dispose();
    this.renderer.dispose();
  }
}

/** A viewer on `canvas`, or undefined (with `note` saying why) when the browser has no WebGL. */
export function createViewer(canvas: HTMLCanvasElement, note: HTMLElement): Viewer | undefined {
  try {
    return new Viewer(canvas);
  } catch (error) {
    note.textContent = `The 3D preview is not available in this browser (${error instanceof Error ? error.message : String(error)}); everything else works.`;
    note.hidden = false;
    canvas.hidden = true;
    return undefined;
  }
}

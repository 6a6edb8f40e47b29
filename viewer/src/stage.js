// The three.js stage: renderer, camera framed on the bake's bounds, orbit controls, lights and ground grid.

import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';

const DEG = Math.PI / 180;

/** A round number ≥ x of the form 1, 2 or 5 × 10^n (grid spacing). */
function niceStep(x) {
  const power = 10 ** Math.floor(Math.log10(x));
  const m = x / power;
  return (m <= 1 ? 1 : m <= 2 ? 2 : m <= 5 ? 5 : 10) * power;
}

/** The side of the ground grid and of collider planes: a few times the scene's extent. */
export function groundSize(bounds) {
  const dx = bounds.max[0] - bounds.min[0];
  const dy = bounds.max[1] - bounds.min[1];
  const dz = bounds.max[2] - bounds.min[2];
  return Math.max(Math.hypot(dx, dy, dz), 1e-3) * 2.5;
}

export class Stage {
  /**
   * @param {HTMLElement} container where the canvas goes
   * @param {object} options antialias, background (css colour), interactive (orbit controls)
   * Throws when WebGL is not available.
   */
  constructor(container, { antialias = true, background = '#1f232a', interactive = true } = {}) {
    this.container = container;
    // An opaque canvas: the compositor copies it instead of blending it over the page.
    this.renderer = new THREE.WebGLRenderer({ antialias, alpha: false, powerPreference: 'high-performance' });
    this.renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
    this.renderer.setClearColor(new THREE.Color(background), 1);
    this.renderer.domElement.id = 'canvas';
    container.appendChild(this.renderer.domElement);

    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.enableDamping = true;
    this.controls.dampingFactor = 0.15;
    this.controls.enabled = interactive;

    this.hemisphere = new THREE.HemisphereLight(0xf4f6ff, 0x80808f, 1.3);
    this.sun = new THREE.DirectionalLight(0xffffff, 2.6);
    this.scene.add(this.hemisphere, this.sun, this.sun.target);
    this.grid = null;
    this.resize();
    window.addEventListener('resize', () => this.resize());
  }

  get canvas() {
    return this.renderer.domElement;
  }

  resize() {
    const width = this.container.clientWidth || window.innerWidth;
    const height = this.container.clientHeight || window.innerHeight;
    this.renderer.setSize(width, height, false);
    this.camera.aspect = width / Math.max(height, 1);
    this.camera.updateProjectionMatrix();
    this.onResize?.();
  }

  /** Pixels per metre at one metre from the camera (sprite sizes in world units). */
  pixelScale() {
    const height = this.renderer.getDrawingBufferSize(new THREE.Vector2()).y;
    return height / (2 * Math.tan((this.camera.fov * DEG) / 2));
  }

  /**
   * Points the camera at the bounds (`{min, max}`) from `azimuth`/`elevation` degrees: target the centre, and
   * the distance at which all eight corners of the box are in view (with a margin); `target`, `distance` and
   * `fov` (vertical, degrees) override.
   */
  frame(bounds, { azimuth = 25, elevation = 16, distance, target, fov = 40 } = {}) {
    const min = new THREE.Vector3(...bounds.min);
    const max = new THREE.Vector3(...bounds.max);
    const centre = target ? new THREE.Vector3(...target) : min.clone().add(max).multiplyScalar(0.5);
    const radius = Math.max(max.clone().sub(min).length() / 2, 1e-3);
    this.camera.fov = fov;
    const back = new THREE.Vector3(
      Math.cos(elevation * DEG) * Math.sin(azimuth * DEG),
      Math.sin(elevation * DEG),
      Math.cos(elevation * DEG) * Math.cos(azimuth * DEG),
    );
    const right = new THREE.Vector3(0, 1, 0).cross(back);
    if (right.lengthSq() < 1e-12) right.set(1, 0, 0); // looking straight down or up
    right.normalize();
    const up = back.clone().cross(right);
    const tanV = Math.tan((fov * DEG) / 2);
    const tanH = tanV * this.camera.aspect;
    let fit = radius * 0.5;
    for (let i = 0; i < 8; i += 1) {
      const corner = new THREE.Vector3(i & 1 ? max.x : min.x, i & 2 ? max.y : min.y, i & 4 ? max.z : min.z);
      const o = corner.sub(centre);
      const z = o.dot(back);
      fit = Math.max(fit, z + Math.abs(o.dot(right)) / tanH, z + Math.abs(o.dot(up)) / tanV);
    }
    const d = distance ?? fit * 1.08;
    this.camera.position.copy(centre).addScaledVector(back, d);
    this.camera.up.set(0, 1, 0);
    this.camera.near = Math.max(d / 1000, 1e-4);
    this.camera.far = d + radius * 50;
    this.camera.updateProjectionMatrix();
    this.controls.target.copy(centre);
    this.controls.update();
    this.sun.position.copy(centre).add(new THREE.Vector3(0.6, 1.4, 0.9).multiplyScalar(radius * 4));
    this.sun.target.position.copy(centre);
    this.radius = radius;
    this.centre = centre;
  }

  /** A ground grid in the plane y = `height` under the bounds (the size of groundSize), spacing a round number. */
  addGrid(bounds, height) {
    const size = groundSize(bounds);
    const step = niceStep(size / 30);
    const cells = Math.max(2, Math.round(size / step));
    const grid = new THREE.GridHelper(cells * step, cells, 0x6b7585, 0x3d434d);
    grid.position.set((bounds.min[0] + bounds.max[0]) / 2, height, (bounds.min[2] + bounds.max[2]) / 2);
    grid.material.transparent = true;
    grid.material.opacity = 0.8;
    grid.material.depthWrite = false;
    grid.renderOrder = -1;
    this.grid = grid;
    this.scene.add(grid);
    return grid;
  }

  render() {
    this.renderer.render(this.scene, this.camera);
  }

  /** The WebGL version and renderer (the GPU, or SwiftShader for software rendering). */
  describeGL() {
    const gl = this.renderer.getContext();
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const renderer = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    return `${gl.getParameter(gl.VERSION)}, ${renderer}`;
  }
}

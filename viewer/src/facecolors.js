// A mesh object's triangles coloured one colour each: the colouring of a soft body's boundary by its tets'
// fields. Per-triangle colours need each triangle to own its three corners, so this is a second, unindexed
// mesh beside the object's own: corner c of triangle f takes the position and the (smooth) normal of vertex
// index[3 f + c] of the object's geometry, and every corner of f the colour of f's value on the ramp.
// Shown in place of the object's plain mesh; hidden again, the plain mesh and its material are back.

import * as THREE from 'three';
import { sampleRamp } from './ramps.js';

const NO_VALUE = [0.5, 0.5, 0.5]; // sRGB grey for a value that is not finite

/** sRGB → linear, per channel: the colour attribute holds linear values, as three.js's vertex colours do. */
const linear = (c) => (c <= 0.04045 ? c / 12.92 : ((c + 0.055) / 1.055) ** 2.4);
const srgb = (c) => (c <= 0.0031308 ? 12.92 * c : 1.055 * c ** (1 / 2.4) - 0.055);

export class FaceColorMesh {
  /** @param {import('./objects.js').MeshObject} source the mesh object whose triangles are coloured */
  constructor(source) {
    this.source = source;
    this.index = source.geometry.index.array;
    this.triangles = this.index.length / 3;
    const corners = this.index.length;
    this.geometry = new THREE.BufferGeometry();
    for (const name of ['position', 'normal', 'color']) {
      const attribute = new THREE.BufferAttribute(new Float32Array(corners * 3), 3).setUsage(THREE.DynamicDrawUsage);
      this.geometry.setAttribute(name, attribute);
    }
    this.material = new THREE.MeshLambertMaterial({
      vertexColors: true,
      side: THREE.DoubleSide,
      polygonOffset: true, // as the plain mesh: the wireframe overlay stays in front
      polygonOffsetFactor: 1,
      polygonOffsetUnits: 1,
    });
    this.mesh = new THREE.Mesh(this.geometry, this.material);
    this.mesh.name = `${source.desc.name} (field colours)`;
    this.mesh.frustumCulled = false;
    this.mesh.visible = false;
    source.group.add(this.mesh);
    this.values = null; // the values painted, one a triangle
  }

  /** Shows the coloured triangles in place of the plain mesh (on), or the plain mesh again (off). */
  setShown(on) {
    this.mesh.visible = on;
    this.source.mesh.visible = !on;
  }

  get shown() {
    return this.mesh.visible;
  }

  /** Copies the source's current positions and normals to the triangles' corners. */
  follow() {
    const { index } = this;
    const from = this.source.geometry.attributes;
    const to = this.geometry.attributes;
    for (const name of ['position', 'normal']) {
      const source = from[name].array;
      const target = to[name].array;
      for (let corner = 0; corner < index.length; corner += 1) {
        const v = 3 * index[corner];
        const c = 3 * corner;
        target[c] = source[v];
        target[c + 1] = source[v + 1];
        target[c + 2] = source[v + 2];
      }
      to[name].needsUpdate = true;
    }
  }

  /** Colours triangle f by `values[f]` on `ramp`, `low` at its start and `high` at its end (clamped). */
  paint(values, ramp, [low, high]) {
    if (values.length !== this.triangles) {
      throw new Error(`${this.source.desc.name}: ${values.length} values for ${this.triangles} triangles`);
    }
    const color = this.geometry.attributes.color;
    const target = color.array;
    const span = high - low;
    for (let f = 0; f < this.triangles; f += 1) {
      const value = values[f];
      const rgb = Number.isFinite(value) ? sampleRamp(ramp, (value - low) / span) : NO_VALUE;
      const r = linear(rgb[0]);
      const g = linear(rgb[1]);
      const b = linear(rgb[2]);
      for (let c = 9 * f; c < 9 * f + 9; c += 3) {
        target[c] = r;
        target[c + 1] = g;
        target[c + 2] = b;
      }
    }
    color.needsUpdate = true;
    this.values = values;
  }

  /** Each triangle's colour as the colour attribute holds it, back in sRGB bytes: [[r, g, b], ...]. */
  colors() {
    const source = this.geometry.attributes.color.array;
    const out = [];
    for (let f = 0; f < this.triangles; f += 1) {
      out.push([0, 1, 2].map((k) => Math.round(255 * srgb(source[9 * f + k]))));
    }
    return out;
  }
}

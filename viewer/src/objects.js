// Scene objects by how they are drawn (the server's "draw" field, python/ressort/viewer/frames.py KINDS):
//   mesh     shaded triangles (cloth), normals recomputed every frame, double-sided, optional wireframe overlay
//   network  points and springs as line segments (spring networks)
//   points   round sprites with per-point colour and size; the count may change every frame (emitters)
// Each object has .group (added to the scene), .update(data) with one object's entry of a frame packet,
// .setVisible(on) and .setWireframe(on).

import * as THREE from 'three';
import { rgbaBytes, shade } from './colors.js';
import { spriteMaterial } from './sprites.js';

class SceneObject {
  constructor(desc) {
    this.desc = desc;
    this.group = new THREE.Group();
    this.group.name = desc.name;
    this.count = 0; // points in the frame shown
  }

  setVisible(on) {
    this.group.visible = on;
  }

  get visible() {
    return this.group.visible;
  }

  setWireframe() {}

  setPixelScale() {}
}

/** Growable sprite buffers: positions, rgba bytes and diameters, filled with defaults where a frame has none. */
class SpriteBuffers {
  constructor(color, size) {
    this.color = rgbaBytes(color);
    this.size = size;
    this.geometry = new THREE.BufferGeometry();
    this.capacity = 0;
    this.defaults = { color: 0, size: 0 }; // how many leading entries hold the default colour / size
  }

  ensure(count, sharedPosition) {
    // The first call allocates even for an empty frame (an emitter's frame 0 has no particles yet).
    const allocated = this.capacity > 0;
    if (allocated && count <= this.capacity && (!sharedPosition || this.geometry.getAttribute('position') === sharedPosition)) {
      return;
    }
    const capacity = sharedPosition ? sharedPosition.count : Math.max(16, 2 ** Math.ceil(Math.log2(count)));
    if (this.capacity > 0) this.geometry.dispose(); // frees the GPU buffers of the smaller attributes
    const position = sharedPosition ?? new THREE.BufferAttribute(new Float32Array(capacity * 3), 3);
    position.setUsage(THREE.DynamicDrawUsage);
    const color = new THREE.BufferAttribute(new Uint8Array(capacity * 4), 4, true).setUsage(THREE.DynamicDrawUsage);
    const size = new THREE.BufferAttribute(new Float32Array(capacity), 1).setUsage(THREE.DynamicDrawUsage);
    this.geometry.setAttribute('position', position);
    this.geometry.setAttribute('pointColor', color);
    this.geometry.setAttribute('pointSize', size);
    this.capacity = capacity;
    this.defaults = { color: 0, size: 0 };
  }

  update(data, { positions = true } = {}) {
    const { count } = data;
    const g = this.geometry;
    if (positions) {
      g.attributes.position.array.set(data.position);
      g.attributes.position.needsUpdate = true;
    }
    const color = g.attributes.pointColor;
    if (data.color) {
      if (data.colorNormalized) color.array.set(data.color);
      else for (let i = 0; i < count * 4; i += 1) color.array[i] = Math.round(255 * data.color[i]);
      color.needsUpdate = true;
      this.defaults.color = 0;
    } else if (this.defaults.color < count) {
      for (let i = this.defaults.color; i < count; i += 1) color.array.set(this.color, i * 4);
      this.defaults.color = count;
      color.needsUpdate = true;
    }
    const size = g.attributes.pointSize;
    if (data.size) {
      size.array.set(data.size);
      size.needsUpdate = true;
      this.defaults.size = 0;
    } else if (this.defaults.size < count) {
      size.array.fill(this.size, this.defaults.size, count);
      this.defaults.size = count;
      size.needsUpdate = true;
    }
    g.setDrawRange(0, count);
    return data.color ? hasTranslucency(data) : false;
  }
}

function hasTranslucency(data) {
  const max = data.colorNormalized ? 255 : 1;
  for (let i = 3; i < data.count * 4; i += 4) if (data.color[i] < max) return true;
  return false;
}

export class PointsObject extends SceneObject {
  constructor(desc, stage) {
    super(desc);
    this.buffers = new SpriteBuffers(desc.color, desc.size ?? stage.radius * 0.02);
    this.material = spriteMaterial();
    this.points = new THREE.Points(this.buffers.geometry, this.material);
    this.points.frustumCulled = false; // the points move: the first frame's bounding sphere is no guide
    this.group.add(this.points);
  }

  update(data) {
    this.buffers.ensure(data.count);
    const translucent = this.buffers.update(data);
    if (translucent !== this.material.transparent) {
      this.material.transparent = translucent;
      this.material.needsUpdate = true;
    }
    this.count = data.count;
  }

  setPixelScale(scale) {
    this.material.uniforms.pixelScale.value = scale;
  }
}

export class MeshObject extends SceneObject {
  constructor(desc, stage, { triangles }) {
    super(desc);
    const n = desc.point_count;
    this.geometry = new THREE.BufferGeometry();
    const position = new THREE.BufferAttribute(new Float32Array(n * 3), 3).setUsage(THREE.DynamicDrawUsage);
    this.geometry.setAttribute('position', position);
    this.geometry.setIndex(new THREE.BufferAttribute(triangles, 1));
    // Lambert: cloth is matte, and it costs a software renderer (SwiftShader) about 20 % less than PBR.
    this.material = new THREE.MeshLambertMaterial({
      color: new THREE.Color(desc.color),
      side: THREE.DoubleSide,
      polygonOffset: true, // keeps the wireframe overlay in front of the faces it outlines
      polygonOffsetFactor: 1,
      polygonOffsetUnits: 1,
    });
    this.mesh = new THREE.Mesh(this.geometry, this.material);
    this.wire = new THREE.Mesh(
      this.geometry,
      new THREE.MeshBasicMaterial({ color: shade(desc.color, -0.55), wireframe: true, transparent: true, opacity: 0.6 }),
    );
    this.wire.visible = false;
    for (const m of [this.mesh, this.wire]) m.frustumCulled = false;
    this.group.add(this.mesh, this.wire);
  }

  update(data) {
    const position = this.geometry.attributes.position;
    if (data.count * 3 !== position.array.length) {
      throw new Error(`${this.desc.name}: ${data.count} points in the frame, the mesh has ${position.count}`);
    }
    position.array.set(data.position);
    position.needsUpdate = true;
    this.geometry.computeVertexNormals();
    this.count = data.count;
  }

  setWireframe(on) {
    this.wire.visible = on;
  }
}

export class NetworkObject extends SceneObject {
  constructor(desc, stage, { springs }) {
    super(desc);
    const n = desc.point_count;
    const position = new THREE.BufferAttribute(new Float32Array(n * 3), 3).setUsage(THREE.DynamicDrawUsage);
    this.lineGeometry = new THREE.BufferGeometry();
    this.lineGeometry.setAttribute('position', position);
    this.lineGeometry.setIndex(new THREE.BufferAttribute(springs, 1));
    this.lines = new THREE.LineSegments(
      this.lineGeometry,
      new THREE.LineBasicMaterial({ color: shade(desc.color, 0.25), transparent: true, opacity: 0.85 }),
    );
    const nodeSize = desc.size ?? (stage.radius * 0.025) / Math.max(1, Math.cbrt(n / 100));
    this.buffers = new SpriteBuffers(desc.color, nodeSize);
    this.buffers.ensure(n, position);
    this.material = spriteMaterial();
    this.material.uniforms.minPixels.value = 1.5;
    this.points = new THREE.Points(this.buffers.geometry, this.material);
    for (const m of [this.lines, this.points]) m.frustumCulled = false;
    this.group.add(this.lines, this.points);
  }

  update(data) {
    const position = this.lineGeometry.attributes.position;
    if (data.count * 3 !== position.array.length) {
      throw new Error(`${this.desc.name}: ${data.count} points in the frame, the network has ${position.count}`);
    }
    position.array.set(data.position);
    position.needsUpdate = true;
    this.buffers.update(data, { positions: false }); // shares the position attribute with the lines
    this.count = data.count;
  }

  setPixelScale(scale) {
    this.material.uniforms.pixelScale.value = scale;
  }
}

const DRAWERS = { mesh: MeshObject, network: NetworkObject, points: PointsObject };

/** The scene object for one entry of the manifest's `objects`; `topology` holds its triangles / springs. */
export function createObject(desc, stage, topology) {
  let draw = desc.draw in DRAWERS ? desc.draw : 'points';
  if (draw === 'mesh' && !(topology.triangles?.length > 0)) draw = 'points';
  if (draw === 'network' && !(topology.springs?.length > 0)) draw = 'points';
  return new DRAWERS[draw](desc, stage, topology);
}

// Motion trails (the lecture's trajectories): for each point of a points object, line segments through its
// positions over the last N frames, fading out with age. Points are matched across frames by their `id`
// attribute when the frames carry one (emitters, whose count changes), else by index.

import * as THREE from 'three';
import { rgbaBytes } from './colors.js';

/** Trails longer than this many vertices in total are not drawn (the object's trail is switched off). */
export const MAX_TRAIL_VERTICES = 2_000_000;

export class Trail {
  constructor(sceneObject) {
    this.object = sceneObject;
    this.color = rgbaBytes(sceneObject.desc.color);
    this.geometry = new THREE.BufferGeometry();
    this.capacity = 0; // vertices
    this.material = new THREE.LineBasicMaterial({ vertexColors: true, transparent: true, depthWrite: false });
    this.lines = new THREE.LineSegments(this.geometry, this.material);
    this.lines.frustumCulled = false;
    this.lines.renderOrder = 1;
    this.tooMany = false;
    sceneObject.group.add(this.lines);
  }

  setVisible(on) {
    this.lines.visible = on;
  }

  _ensure(vertices) {
    // The first call allocates even for no vertex (a trail of particles that are not born yet).
    if (this.capacity > 0 && vertices <= this.capacity) return;
    const capacity = Math.max(64, 2 ** Math.ceil(Math.log2(vertices)));
    if (this.capacity > 0) this.geometry.dispose();
    this.geometry.setAttribute(
      'position',
      new THREE.BufferAttribute(new Float32Array(capacity * 3), 3).setUsage(THREE.DynamicDrawUsage),
    );
    this.geometry.setAttribute(
      'color',
      new THREE.BufferAttribute(new Uint8Array(capacity * 4), 4, true).setUsage(THREE.DynamicDrawUsage),
    );
    this.capacity = capacity;
  }

  /**
   * Rebuilds the trail from `history`: this object's entries of consecutive frames, oldest first, the frame
   * shown last; `length` is the full trail length in frames (the history is shorter near frame 0). Missing
   * frames (undefined) break the trail there.
   */
  update(history, length) {
    const newest = history[history.length - 1];
    if (!newest) {
      this.geometry.setDrawRange(0, 0);
      return;
    }
    const count = newest.count;
    const steps = history.length - 1;
    const vertices = count * steps * 2;
    this.tooMany = count * Math.max(length - 1, 1) * 2 > MAX_TRAIL_VERTICES;
    if (this.tooMany || steps < 1) {
      this.geometry.setDrawRange(0, 0);
      return;
    }
    this._ensure(vertices);
    const out = this.geometry.attributes.position.array;
    const rgba = this.geometry.attributes.color.array;
    // Index of each newest point in every frame of the window: by id when the frames carry ids, else the same index.
    const lookups = history.map((entry) => (entry && newest.id && entry.id ? idLookup(entry) : null));
    const color = this.color;
    let v = 0;
    for (let p = 0; p < count; p += 1) {
      const id = newest.id ? newest.id[p] : undefined;
      let previous = -1; // index in the previous frame of the window, or -1
      for (let j = 0; j <= steps; j += 1) {
        const entry = history[j];
        let index = -1;
        if (entry) {
          if (id !== undefined && lookups[j]) index = lookups[j].get(id) ?? -1;
          else if (p < entry.count) index = p;
        }
        if (j > 0 && index >= 0 && previous >= 0) {
          const a = history[j - 1].position;
          const b = entry.position;
          out[v * 3] = a[previous * 3];
          out[v * 3 + 1] = a[previous * 3 + 1];
          out[v * 3 + 2] = a[previous * 3 + 2];
          out[v * 3 + 3] = b[index * 3];
          out[v * 3 + 4] = b[index * 3 + 1];
          out[v * 3 + 5] = b[index * 3 + 2];
          const alphaA = Math.round(200 * ((j - 1) / steps) ** 1.5);
          const alphaB = Math.round(200 * (j / steps) ** 1.5);
          rgba.set(color, v * 4);
          rgba[v * 4 + 3] = alphaA;
          rgba.set(color, v * 4 + 4);
          rgba[v * 4 + 7] = alphaB;
          v += 2;
        }
        previous = index;
      }
    }
    this.geometry.attributes.position.needsUpdate = true;
    this.geometry.attributes.color.needsUpdate = true;
    this.geometry.setDrawRange(0, v);
  }
}

/** id → index for one frame's entry (cached on the entry). */
function idLookup(entry) {
  if (!entry._ids) {
    entry._ids = new Map();
    for (let i = 0; i < entry.count; i += 1) entry._ids.set(entry.id[i], i);
  }
  return entry._ids;
}

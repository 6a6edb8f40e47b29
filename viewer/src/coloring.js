// Colouring the soft bodies by a per-tet field: none (the plain material), the von Mises stress [Pa] or the
// volume ratio J. Each boundary triangle takes its tet's value (the frame packets carry them per triangle:
// python/ressort/viewer/fields.py), on a ramp whose range is fixed over the whole bake (api/fields, read once,
// when a colouring is first chosen), so colours compare across frames and bodies. Every frame shown
// repaints the coloured bodies; objects that are not soft bodies are left alone.
//
// A soft body drawn by its embedded surface is coloured on its tet boundary instead: the bake does not record
// which tet carries each vertex of the surface. While a colouring is on, the boundary is shown and the
// surface hidden; back to none, both are as they were.

import { fetchFields } from './api.js';
import { FaceColorMesh } from './facecolors.js';
import { Legend } from './legend.js';
import { RAMPS } from './ramps.js';

/** The colourings, in the order the panel lists them: the frame packet's attribute and the ramp of each. */
export const MODES = {
  none: { label: 'none' },
  stress: { label: 'von Mises stress', ramp: RAMPS.viridis },
  volume_ratio: {
    label: 'volume ratio J',
    ramp: RAMPS.coolwarm,
    note: 'blue: compressed (J < 1), red: stretched (J > 1)',
  },
};

export class FieldColoring {
  /** @param viewer the Viewer, its objects built; @param legendElement where the legend goes */
  constructor(viewer, legendElement) {
    this.viewer = viewer;
    this.mode = 'none';
    this.bodies = new Map(); // object index → {object, faces: FaceColorMesh, entry: its latest frame entry}
    for (const object of viewer.objects) {
      if (object.desc.fields && object.geometry?.index) {
        this.bodies.set(object.desc.index, { object, faces: new FaceColorMesh(object), entry: null });
      }
    }
    this.legend = new Legend(legendElement);
    this.fields = null; // api/fields, once loaded
    this.loading = null;
    this.swapped = []; // [{body, surface, bodyVisible, surfaceVisible}] while a colouring is on
    this.ticket = 0; // the latest setMode() wins
  }

  /** Whether the bake has anything to colour. */
  get available() {
    return this.bodies.size > 0;
  }

  /** Takes object `entry.index`'s frame entry (after the object's own update) and repaints it if coloured. */
  update(entry) {
    const body = this.bodies.get(entry.index);
    if (!body) return;
    body.entry = entry;
    if (this.mode !== 'none') this._paint(body);
  }

  /**
   * Colours by `mode` (a key of MODES): resolves {ok: true, mode} once the bodies are painted, or
   * {ok: false, mode, error} when the bake has no soft body or its fields cannot be loaded (nothing changes).
   */
  async setMode(mode) {
    if (!(mode in MODES)) {
      return { ok: false, mode, error: `no colouring ${JSON.stringify(mode)}: ${Object.keys(MODES).join(', ')}` };
    }
    if (mode !== 'none' && !this.available) return { ok: false, mode, error: 'the bake has no soft body to colour' };
    const ticket = ++this.ticket;
    if (mode !== 'none' && !this.fields) {
      try {
        this.loading ??= fetchFields();
        this.fields = await this.loading;
      } catch (error) {
        this.loading = null;
        return { ok: false, mode, error: `the soft bodies' fields cannot be loaded: ${error?.message ?? error}` };
      }
    }
    if (ticket !== this.ticket) return { ok: true, mode, superseded: true };
    const was = this.mode;
    this.mode = mode;
    if (was === 'none' && mode !== 'none') this._showBoundaries();
    if (was !== 'none' && mode === 'none') this._restoreSurfaces();
    for (const body of this.bodies.values()) {
      body.faces.setShown(mode !== 'none');
      if (mode !== 'none') this._paint(body);
    }
    this._legend();
    return { ok: true, mode };
  }

  /** The range the ramp spans for the current mode, or null. */
  get range() {
    return this.mode === 'none' ? null : (this.fields?.fields[this.mode]?.range ?? null);
  }

  _paint(body) {
    const values = body.entry?.[this.mode];
    const range = this.range;
    if (!values || !range) return;
    body.faces.follow();
    body.faces.paint(values, MODES[this.mode].ramp, range);
  }

  /** Soft bodies drawn by an embedded surface: their boundary shown, the surface hidden. */
  _showBoundaries() {
    this.swapped = [];
    for (const entry of this.fields.objects) {
      const body = this.bodies.get(entry.index)?.object;
      const surface = entry.surface === null ? undefined : this.viewer.objects[entry.surface];
      if (!body || !surface) continue;
      this.swapped.push({ body, surface, bodyVisible: body.visible, surfaceVisible: surface.visible });
      body.setVisible(true);
      surface.setVisible(false);
    }
  }

  _restoreSurfaces() {
    for (const { body, surface, bodyVisible, surfaceVisible } of this.swapped) {
      body.setVisible(bodyVisible);
      surface.setVisible(surfaceVisible);
    }
    this.swapped = [];
  }

  _legend() {
    if (this.mode === 'none') {
      this.legend.hide();
      return;
    }
    const field = this.fields.fields[this.mode];
    const { label, ramp, note } = MODES[this.mode];
    if (!field?.range) {
      this.legend.showNote(label, 'no finite value in the bake');
      return;
    }
    const notes = note ? [note] : [];
    for (const { body, surface } of this.swapped) {
      notes.push(
        `${body.desc.name}: coloured on its tet boundary, shown in place of ${surface.desc.name} ` +
          '(the bake does not record which tet carries each surface vertex)',
      );
    }
    this.legend.show(field, ramp, { frames: this.fields.frames, frameCount: this.fields.frame_count, notes });
  }

  /** What the page's hook reports: the mode, the range and the legend's text. */
  state() {
    const field = this.mode === 'none' ? null : this.fields.fields[this.mode];
    return {
      mode: this.mode,
      available: this.available,
      range: this.range,
      unit: field?.unit ?? null,
      legend: this.legend.text(),
    };
  }

  /** Object `name`'s painted triangles: {shown, values, colors (sRGB bytes)}, or null if it is no soft body. */
  faceColors(name) {
    const body = [...this.bodies.values()].find((b) => b.object.desc.name === name);
    if (!body) return null;
    const { faces } = body;
    return { shown: faces.shown, values: faces.values ? Array.from(faces.values) : null, colors: faces.colors() };
  }
}

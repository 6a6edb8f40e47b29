// The info panel: frame, time, render fps, the objects (kind, points, visibility), the colouring of soft
// bodies (a bake with soft bodies only), and the run's report (status, energy now and over the run, warnings,
// failure).

import { MODES } from './coloring.js';
import { showMessage } from './message.js';
import { throttled } from './throttle.js';

const el = (id) => document.getElementById(id);

function text(id, value) {
  const node = el(id);
  if (node) node.textContent = value;
}

const format = (x, digits = 4) => (x === null || x === undefined ? '–' : Number(x).toPrecision(digits));

export class InfoPanel {
  constructor(viewer) {
    this.viewer = viewer;
    const { manifest } = viewer;
    text('title', manifest.name);
    const status = el('status');
    status.textContent = manifest.status;
    status.dataset.status = manifest.status;
    this._objects();
    this._coloring();
    this._report();
    this._energyPlot();
    const update = throttled(() => this.update(), 100, () => viewer.playing);
    viewer.onChange((what) => {
      if (what === 'frame' || what === 'error' || what === 'play') update();
      if (what === 'options') {
        this._syncVisibility();
        this._syncColoring();
      }
    });
    setInterval(() => text('fps-readout', `${viewer.renderFps().toFixed(0)} fps`), 500);
  }

  _objects() {
    const list = el('objects');
    list.replaceChildren();
    this.viewer.objects.forEach((object) => {
      const { desc } = object;
      const item = document.createElement('li');
      const label = document.createElement('label');
      const box = document.createElement('input');
      box.type = 'checkbox';
      box.checked = object.visible;
      box.dataset.object = desc.name;
      box.addEventListener('change', () => this.viewer.setVisible(desc.index, box.checked));
      const swatch = document.createElement('span');
      swatch.className = 'swatch';
      swatch.style.background = desc.color;
      const name = document.createElement('span');
      name.className = 'name';
      name.textContent = desc.name;
      const meta = document.createElement('span');
      meta.className = 'meta';
      meta.dataset.points = desc.index;
      label.append(box, swatch, name, meta);
      item.append(label);
      list.append(item);
    });
    this._syncVisibility();
  }

  _syncVisibility() {
    for (const box of el('objects').querySelectorAll('input[type=checkbox]')) {
      const object = this.viewer.objects.find((o) => o.desc.name === box.dataset.object);
      if (object) box.checked = object.visible;
    }
  }

  /** The "colour by" choice: none (the default), von Mises stress, volume ratio. */
  _coloring() {
    const { coloring } = this.viewer;
    el('coloring-section').hidden = !coloring.available;
    const select = el('coloring');
    for (const [mode, { label }] of Object.entries(MODES)) select.add(new Option(label, mode));
    select.addEventListener('change', async () => {
      const result = await this.viewer.setColoring(select.value);
      if (!result.ok) showMessage(result.error);
      this._syncColoring();
    });
    this._syncColoring();
  }

  _syncColoring() {
    el('coloring').value = this.viewer.coloring.mode;
  }

  _report() {
    const { manifest } = this.viewer;
    const report = manifest.report;
    const rows = [
      ['integrator', `${manifest.integrator ?? '–'}${manifest.substeps ? ` × ${manifest.substeps}` : ''}`],
      ['frames', `${manifest.frame_count} of ${manifest.frames_planned} at ${manifest.fps} fps`],
      ['points', manifest.point_count.toLocaleString('en')],
    ];
    if (report) {
      if (report.wall_time_s !== null && report.wall_time_s !== undefined) {
        rows.push(['wall time', `${report.wall_time_s.toFixed(2)} s`]);
      }
      if (report.steps_accepted !== undefined) {
        rows.push(['steps', `${report.steps_accepted} (${report.steps_rejected ?? 0} rejected)`]);
      }
      if (report.energy_relative_spread !== undefined && report.energy_relative_spread !== null) {
        rows.push(['energy spread', format(report.energy_relative_spread, 3)]);
      }
    }
    const run = el('run');
    run.replaceChildren();
    for (const [key, value] of rows) {
      const dt = document.createElement('dt');
      dt.textContent = key;
      const dd = document.createElement('dd');
      dd.textContent = value;
      run.append(dt, dd);
    }
    const warnings = el('warnings');
    warnings.replaceChildren();
    const lines = [];
    if (manifest.failure) lines.push(['failure', manifest.failure]);
    if (report?.failure && report.failure !== manifest.failure) lines.push(['failure', report.failure]);
    for (const w of report?.warnings ?? []) lines.push(['warning', w]);
    for (const w of report?.expect_failures ?? []) lines.push(['warning', `expect: ${w}`]);
    if (!report) lines.push(['note', 'no report.json in the bake']);
    for (const [kind, line] of lines) {
      const li = document.createElement('li');
      li.className = kind;
      li.textContent = line;
      warnings.append(li);
    }
  }

  /** The energy per frame as a small line plot; the current frame is marked in update(). */
  _energyPlot() {
    const canvas = el('energy-plot');
    const energy = this.viewer.manifest.report?.energy ?? [];
    const values = energy.filter((e) => e !== null);
    if (!canvas || values.length < 2) {
      if (canvas) canvas.hidden = true;
      return;
    }
    this.energyRange = [Math.min(...values), Math.max(...values)];
    this.energy = energy;
  }

  _drawEnergy(k) {
    const canvas = el('energy-plot');
    if (!this.energy || !canvas) return;
    const ctx = canvas.getContext('2d');
    const { width, height } = canvas;
    const [low, high] = this.energyRange;
    const span = high - low || Math.abs(high) || 1;
    const x = (i) => (i / Math.max(this.energy.length - 1, 1)) * (width - 4) + 2;
    const y = (e) => height - 4 - ((e - low) / span) * (height - 8);
    if (!this.energyLine) {
      // The curve is drawn once, off screen; each update copies it and adds the marker.
      this.energyLine = document.createElement('canvas');
      this.energyLine.width = width;
      this.energyLine.height = height;
      const line = this.energyLine.getContext('2d');
      line.strokeStyle = '#9fb4d9';
      line.lineWidth = 1.5;
      line.beginPath();
      let started = false;
      this.energy.forEach((e, i) => {
        if (e === null) {
          started = false;
          return;
        }
        if (started) line.lineTo(x(i), y(e));
        else line.moveTo(x(i), y(e));
        started = true;
      });
      line.stroke();
    }
    ctx.clearRect(0, 0, width, height);
    ctx.drawImage(this.energyLine, 0, 0);
    if (k >= 0) {
      ctx.strokeStyle = '#f2b134';
      ctx.beginPath();
      ctx.moveTo(x(k), 0);
      ctx.lineTo(x(k), height);
      ctx.stroke();
    }
  }

  update() {
    const v = this.viewer;
    const k = v.shown;
    text('frame-readout', k >= 0 ? `${k} / ${v.frameCount - 1}` : '–');
    text('time-readout', v.time !== undefined ? `${v.time.toFixed(3)} s` : '–');
    const energy = v.manifest.report?.energy?.[k];
    text('energy-readout', energy !== undefined && energy !== null ? `${format(energy, 5)} J` : '–');
    for (const object of v.objects) {
      const meta = el('objects').querySelector(`[data-points="${object.desc.index}"]`);
      if (meta) {
        const trail = v.trails.get(object.desc.index);
        const note = trail?.tooMany && v.trailsOn ? ', trail off: too many points' : '';
        meta.textContent = `${object.desc.kind}, ${object.count.toLocaleString('en')} points${note}`;
      }
    }
    this._drawEnergy(k);
  }
}

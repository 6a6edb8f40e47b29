// Playback controls: play/pause, frame slider, step buttons, speed, loop, trails and wireframe toggles, and
// the keyboard: space play/pause, ←/→ one frame (Shift: ten), Home/End first/last, L loop, T trails,
// W wireframe, C the soft bodies' colouring (none → stress → volume ratio), +/− speed, H help.

import { MODES } from './coloring.js';
import { showMessage } from './message.js';
import { throttled } from './throttle.js';

const SPEEDS = [0.25, 0.5, 1, 2, 4];
const el = (id) => document.getElementById(id);

export class Controls {
  constructor(viewer) {
    this.viewer = viewer;
    const slider = el('slider');
    slider.max = String(Math.max(viewer.frameCount - 1, 0));
    slider.addEventListener('input', () => viewer.show(Number(slider.value)));
    el('play').addEventListener('click', () => viewer.toggle());
    el('first').addEventListener('click', () => this.jump(0));
    el('back').addEventListener('click', () => viewer.step(-1));
    el('forward').addEventListener('click', () => viewer.step(1));
    el('last').addEventListener('click', () => this.jump(viewer.frameCount - 1));
    const speed = el('speed');
    for (const s of SPEEDS) speed.add(new Option(`${s}×`, String(s), false, s === viewer.speed));
    speed.addEventListener('change', () => viewer.setSpeed(Number(speed.value)));
    this._toggle('loop', () => viewer.loop, (on) => viewer.setLoop(on));
    this._toggle('trails', () => viewer.trailsOn, (on) => viewer.setTrails(on));
    this._toggle('wireframe', () => viewer.wireframe, (on) => viewer.setWireframe(on));
    el('help-button').addEventListener('click', () => this.help());
    window.addEventListener('keydown', (event) => this.key(event));
    const sync = throttled(() => this.sync(), 66, () => viewer.playing);
    viewer.onChange((what) => (what === 'frame' ? sync() : this.sync()));
    this.sync();
  }

  _toggle(id, get, set) {
    const box = el(id);
    box.checked = get();
    box.addEventListener('change', () => set(box.checked));
  }

  jump(k) {
    this.viewer.pause();
    return this.viewer.show(k);
  }

  help() {
    const help = el('help');
    help.hidden = !help.hidden;
  }

  key(event) {
    if (event.target instanceof HTMLInputElement && event.target.type !== 'range' && event.target.type !== 'checkbox') {
      return;
    }
    if (event.ctrlKey || event.metaKey || event.altKey) return;
    const v = this.viewer;
    const handled = {
      ' ': () => v.toggle(),
      ArrowLeft: () => v.step(event.shiftKey ? -10 : -1),
      ArrowRight: () => v.step(event.shiftKey ? 10 : 1),
      Home: () => this.jump(0),
      End: () => this.jump(v.frameCount - 1),
      l: () => v.setLoop(!v.loop),
      t: () => v.setTrails(!v.trailsOn),
      w: () => v.setWireframe(!v.wireframe),
      c: () => this.nextColoring(),
      '+': () => this.speedStep(1),
      '=': () => this.speedStep(1),
      '-': () => this.speedStep(-1),
      h: () => this.help(),
      '?': () => this.help(),
    }[event.key.length === 1 ? event.key.toLowerCase() : event.key];
    if (handled) {
      event.preventDefault();
      handled();
    }
  }

  /** The next colouring of MODES after the current one (none after the last); only with soft bodies. */
  async nextColoring() {
    const { coloring } = this.viewer;
    if (!coloring.available) return;
    const modes = Object.keys(MODES);
    const result = await this.viewer.setColoring(modes[(modes.indexOf(coloring.mode) + 1) % modes.length]);
    if (!result.ok) showMessage(result.error);
  }

  speedStep(direction) {
    const i = SPEEDS.indexOf(this.viewer.speed);
    const next = SPEEDS[Math.min(SPEEDS.length - 1, Math.max(0, (i < 0 ? 2 : i) + direction))];
    this.viewer.setSpeed(next);
  }

  sync() {
    const v = this.viewer;
    const slider = el('slider');
    if (v.shown >= 0 && document.activeElement !== slider) slider.value = String(v.shown);
    else if (v.shown >= 0 && !v.playing) slider.value = String(v.shown);
    el('slider-label').textContent = `${Math.max(v.shown, 0)} / ${v.frameCount - 1}`;
    const play = el('play');
    play.textContent = v.playing ? '❚❚' : '▶';
    play.setAttribute('aria-label', v.playing ? 'pause' : 'play');
    el('speed').value = String(v.speed);
    el('loop').checked = v.loop;
    el('trails').checked = v.trailsOn;
    el('wireframe').checked = v.wireframe;
  }
}

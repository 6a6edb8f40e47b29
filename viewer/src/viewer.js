// The viewer: the bake's objects on the stage, the playhead, and what the page's API exposes.
// Frames come from the FrameStore; a frame is drawn as soon as its data is there, playback waits for data
// rather than skipping ahead of it, and a frame that cannot be read shows a message and is passed over.

import { fetchTopology } from './api.js';
import { createCollider, groundHeight, moveCollider } from './colliders.js';
import { FieldColoring } from './coloring.js';
import { FrameStore } from './frames.js';
import { clearMessage, showMessage } from './message.js';
import { createObject } from './objects.js';
import { Trail } from './trails.js';

const nextFrame = () => new Promise((resolve) => requestAnimationFrame(() => resolve()));
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));

/** Median and percentile of an array of numbers. */
function percentile(values, p) {
  if (values.length === 0) return null;
  const sorted = [...values].sort((a, b) => a - b);
  const i = Math.min(sorted.length - 1, Math.max(0, Math.round((p / 100) * (sorted.length - 1))));
  return sorted[i];
}

export class Viewer {
  constructor(manifest, stage, params) {
    this.manifest = manifest;
    this.stage = stage;
    this.params = params;
    this.frameCount = manifest.frame_count;
    this.fps = manifest.fps;
    this.objects = [];
    this.trails = new Map(); // object index → Trail
    this.colliders = [];
    this.shown = -1; // frame on screen
    this.playhead = 0; // fractional frame while playing
    this.playing = false;
    this.speed = params.speed;
    this.loop = params.loop;
    this.trailsOn = params.trails;
    this.trailLength = params.trailLength;
    this.wireframe = params.wireframe;
    this.ticket = 0; // the latest show() request wins
    this.dirty = true;
    this.lastTick = null;
    this.renders = []; // timestamps of recent renders (render fps)
    this.renderCount = 0;
    this.stalls = 0; // ticks where playback waited for a frame
    this.perf = null; // frame-time recording (measure())
    this.listeners = new Set();
    this.lastError = null;
  }

  /** Loads the topology, builds the scene objects, colliders and grid, and frames the camera. */
  async init() {
    const { manifest, stage, params } = this;
    const bounds = manifest.bounds;
    stage.frame(bounds, params.camera);
    for (const desc of manifest.objects) {
      const topology = {};
      if (desc.draw === 'mesh' && desc.triangles) topology.triangles = await fetchTopology(desc.index, 'triangles');
      if (desc.draw === 'network' && desc.springs) topology.springs = await fetchTopology(desc.index, 'springs');
      const object = createObject(desc, stage, topology);
      object.setWireframe(this.wireframe);
      if (params.hide.includes(desc.name) || desc.hidden) object.setVisible(false);
      stage.scene.add(object.group);
      this.objects.push(object);
      if (desc.draw === 'points') {
        const trail = new Trail(object);
        trail.setVisible(this.trailsOn);
        this.trails.set(desc.index, trail);
      }
    }
    this.coloring = new FieldColoring(this, document.getElementById('legend'));
    for (const collider of manifest.colliders) {
      const mesh = createCollider(collider, bounds);
      if (mesh) {
        mesh.visible = params.colliders;
        stage.scene.add(mesh);
        this.colliders.push(mesh);
      }
    }
    if (params.grid) stage.addGrid(bounds, groundHeight(manifest.colliders) ?? bounds.min[1]);
    stage.onResize = () => this._pixelScale();
    this._pixelScale();
    const frameBytes = 12 * Math.max(manifest.point_count, 1) + 1024;
    this.store = new FrameStore(this.frameCount, {
      budgetBytes: Math.max(256 * 2 ** 20, 4 * frameBytes),
      minFrames: this.trailLength + 16,
    });
    stage.controls.addEventListener('change', () => {
      this.dirty = true;
    });
    requestAnimationFrame((t) => this._tick(t));
  }

  _pixelScale() {
    const scale = this.stage.pixelScale();
    for (const object of this.objects) object.setPixelScale(scale);
    this.dirty = true;
  }

  onChange(listener) {
    this.listeners.add(listener);
  }

  _emit(what) {
    for (const listener of this.listeners) listener(what, this);
  }

  /** Puts frame `frame`'s data on the objects and their trails (the data must be in the store). */
  _apply(frame) {
    for (const entry of frame.objects) {
      const object = this.objects[entry.index];
      if (!object) continue;
      object.update(entry);
      this.coloring.update(entry);
      const trail = this.trails.get(entry.index);
      if (trail && this.trailsOn) trail.update(this._history(frame.frame, entry.index), this.trailLength);
    }
    this.shown = frame.frame;
    this.time = frame.time;
    for (const collider of this.colliders) moveCollider(collider, frame.time);
    this.dirty = true;
    if (this.lastError !== null) {
      this.lastError = null;
      clearMessage('error');
    }
    if (this.perf) this.perf.shown += 1;
    this._emit('frame');
  }

  /** Object `index`'s entries over the trail window ending at frame `k` (cached frames only). */
  _history(k, index) {
    const history = [];
    for (let j = Math.max(0, k - this.trailLength + 1); j <= k; j += 1) {
      const frame = this.store.peek(j);
      history.push(frame ? frame.objects.find((o) => o.index === index) : undefined);
    }
    return history;
  }

  _trailFrames(k) {
    if (!this.trailsOn || this.trails.size === 0) return [];
    const frames = [];
    for (let j = Math.max(0, k - this.trailLength + 1); j < k; j += 1) frames.push(j);
    return frames;
  }

  _fail(k, error) {
    const text = String(error?.message ?? error);
    this.lastError = { frame: k, message: text };
    showMessage(text.startsWith(`frame ${k}`) ? text : `frame ${k}: ${text}`);
    this._emit('error');
  }

  /**
   * Shows frame `k` (and its trail window): resolves {ok: true, frame} once it is drawn and presented, or
   * {ok: false, frame, error} when it cannot be loaded (the message element then says why).
   */
  async show(k) {
    k = Math.max(0, Math.min(this.frameCount - 1, Math.round(k)));
    const ticket = ++this.ticket;
    this.playhead = k;
    let frame;
    try {
      frame = await this.store.get(k);
      await Promise.allSettled(this._trailFrames(k).map((j) => this.store.get(j, { retry: false })));
    } catch (error) {
      if (ticket === this.ticket) this._fail(k, error);
      return { ok: false, frame: k, error: String(error?.message ?? error) };
    }
    if (ticket !== this.ticket) return { ok: true, frame: k, superseded: true };
    try {
      this._apply(frame);
    } catch (error) {
      this._fail(k, error);
      return { ok: false, frame: k, error: String(error?.message ?? error) };
    }
    this._render(performance.now());
    this.store.prefetch(k + 1, 4, this.loop);
    await nextFrame();
    return { ok: true, frame: k };
  }

  _render(now) {
    this.stage.render();
    this.dirty = false;
    this.renderCount += 1;
    this.renders.push(now);
    while (this.renders.length > 2 && now - this.renders[0] > 1000) this.renders.shift();
  }

  /** Frames drawn per second over the last second. */
  renderFps() {
    const r = this.renders;
    if (r.length < 2) return 0;
    return ((r.length - 1) * 1000) / (r[r.length - 1] - r[0]);
  }

  _tick(now) {
    requestAnimationFrame((t) => this._tick(t));
    const start = performance.now();
    const dt = this.lastTick === null ? 0 : Math.min((now - this.lastTick) / 1000, 0.1);
    if (this.perf && this.playing && this.lastTick !== null) this.perf.intervals.push(now - this.lastTick);
    this.lastTick = now;
    if (this.playing) this._advance(dt);
    if (this.stage.controls.enabled && this.stage.controls.update()) this.dirty = true;
    if (this.dirty) this._render(now);
    if (this.perf && this.playing) this.perf.work.push(performance.now() - start);
  }

  _advance(dt) {
    const n = this.frameCount;
    let target = this.playhead + dt * this.fps * this.speed;
    if (Math.floor(target) >= n) {
      if (this.loop) {
        target -= n * Math.floor(target / n);
      } else {
        target = n - 1;
        this.pause();
      }
    }
    const k = Math.floor(target);
    const ahead = Math.max(6, Math.ceil(this.fps * this.speed * 0.25));
    this.store.prefetch(k + 1, ahead, this.loop);
    if (k === this.shown) {
      this.playhead = target;
      return;
    }
    const frame = this.store.peek(k);
    if (frame) {
      this.playhead = target;
      try {
        this._apply(frame);
      } catch (error) {
        this._fail(k, error);
      }
    } else if (this.store.error(k)) {
      this.playhead = target; // pass over a broken frame, saying so
      if (this.lastError?.frame !== k) this._fail(k, this.store.error(k));
    } else {
      this.stalls += 1; // wait for the data: do not run ahead of it
      if (this.perf) this.perf.stalls += 1;
      this.store.get(k).catch(() => {});
    }
  }

  play() {
    if (this.playing) return;
    if (!this.loop && this.shown >= this.frameCount - 1) this.playhead = 0;
    this.playing = true;
    this._emit('play');
  }

  pause() {
    if (!this.playing) return;
    this.playing = false;
    this.playhead = Math.max(this.shown, 0);
    this._emit('play');
  }

  toggle() {
    if (this.playing) this.pause();
    else this.play();
  }

  step(delta) {
    this.pause();
    const n = this.frameCount;
    let k = this.shown + delta;
    if (this.loop) k = ((k % n) + n) % n;
    return this.show(k);
  }

  setSpeed(speed) {
    this.speed = Math.min(16, Math.max(1 / 16, speed));
    this._emit('options');
  }

  setLoop(on) {
    this.loop = on;
    this._emit('options');
  }

  setTrails(on) {
    this.trailsOn = on;
    for (const trail of this.trails.values()) trail.setVisible(on);
    if (on && this.shown >= 0) this.show(this.shown);
    this.dirty = true;
    this._emit('options');
  }

  setWireframe(on) {
    this.wireframe = on;
    for (const object of this.objects) object.setWireframe(on);
    this.dirty = true;
    this._emit('options');
  }

  setVisible(nameOrIndex, on) {
    const object = this.objects.find((o) => o.desc.name === nameOrIndex || o.desc.index === nameOrIndex);
    if (!object) throw new Error(`no object ${nameOrIndex}`);
    object.setVisible(on);
    this.dirty = true;
    this._emit('options');
  }

  /**
   * Colours the soft bodies by `mode` ('none', 'stress' or 'volume_ratio'): resolves {ok, mode, error?} once
   * the bodies are painted (the first colouring loads the fields' ranges over the bake).
   */
  async setColoring(mode) {
    const result = await this.coloring.setMode(mode);
    if (result.ok) {
      this.dirty = true;
      this._emit('options');
    }
    return result;
  }

  /** Redraws now and resolves once the picture is presented. */
  async redraw() {
    this._render(performance.now());
    await nextFrame();
  }

  stats() {
    return {
      frame: this.shown,
      time: this.time ?? null,
      frameCount: this.frameCount,
      playing: this.playing,
      speed: this.speed,
      loop: this.loop,
      fps: this.renderFps(),
      renders: this.renderCount,
      stalls: this.stalls,
      error: this.lastError,
      coloring: this.coloring.mode,
      cache: { frames: this.store.cache.size, bytes: this.store.bytes, ...this.store.stats },
      objects: this.objects.map((o) => ({
        name: o.desc.name,
        draw: o.desc.draw,
        points: o.count,
        visible: o.visible,
        trail: this.trails.has(o.desc.index) ? !this.trails.get(o.desc.index).tooMany : null,
      })),
    };
  }

  /**
   * Plays for `seconds` from frame `from` and records every requestAnimationFrame interval and the script time
   * of each tick: the frame-time benchmark (ressort bench viewer-cloth).
   */
  async measure(seconds = 5, { from = 0, warmup = 1 } = {}) {
    await this.show(from);
    this.play();
    await sleep(warmup * 1000); // let the cache fill and the shaders compile
    const started = performance.now();
    const startFrame = this.shown;
    this.perf = { intervals: [], work: [], shown: 0, stalls: 0 };
    await sleep(seconds * 1000);
    const perf = this.perf;
    this.perf = null;
    const elapsed = (performance.now() - started) / 1000;
    this.pause();
    const median = percentile(perf.intervals, 50);
    return {
      seconds: elapsed,
      ticks: perf.intervals.length,
      frame_time_ms: { median, p95: percentile(perf.intervals, 95), max: Math.max(...perf.intervals) },
      script_ms: { median: percentile(perf.work, 50), p95: percentile(perf.work, 95) },
      fps: median ? 1000 / median : null,
      ticks_per_second: perf.intervals.length / elapsed,
      bake_frames_shown: perf.shown,
      bake_frames_expected: Math.round(elapsed * this.fps * this.speed),
      stalls: perf.stalls,
      start_frame: startFrame,
      intervals_ms: perf.intervals,
    };
  }
}

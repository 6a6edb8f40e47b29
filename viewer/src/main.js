// Entry point: reads the URL parameters, loads the bake's description, builds the viewer and its UI, shows
// the first frame and exposes window.ressortViewer (the hook `ressort render` and the tests drive):
//   ready: Promise (resolves once the first frame is drawn, or the page has shown why it cannot be)
//   frameCount, fps, setFrame(k) → Promise<{ok, frame, error?}> (resolves once frame k is on screen),
//   play(), pause(), stats(), setVisible(name, on), setTrails(on), setWireframe(on), redraw(), webgl(),
//   setColoring(mode) → Promise<{ok, mode, error?}>, coloring() (mode, range, unit, legend text),
//   faceColors(name) (a soft body's painted triangles: values and sRGB colours),
//   measure(seconds, {from, warmup}) (frame times while playing), error (why the page could not load)

import { fetchManifest } from './api.js';
import { Controls } from './controls.js';
import { showFatal, showMessage } from './message.js';
import { InfoPanel } from './panel.js';
import { readParams } from './params.js';
import { Stage } from './stage.js';
import { Viewer } from './viewer.js';

const api = { error: null, frameCount: 0 };
window.ressortViewer = api;

/** Whether WebGL works here, and whether it is a software renderer (SwiftShader, llvmpipe: no GPU). */
function probeWebGL() {
  try {
    const canvas = document.createElement('canvas');
    const gl = canvas.getContext('webgl2') || canvas.getContext('webgl');
    if (!gl) return { available: false };
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = String(info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER));
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return { available: true, software: /swiftshader|llvmpipe|softpipe|software/i.test(name), name };
  } catch {
    return { available: false };
  }
}

async function boot() {
  const params = readParams();
  if (!params.ui) document.body.classList.add('bare');
  const webgl = probeWebGL();
  if (!webgl.available) {
    throw new Error('WebGL is not available in this browser, so the bake cannot be drawn (try another browser)');
  }
  const manifest = await fetchManifest();
  document.title = `${manifest.name} — ressort viewer`;
  const stage = new Stage(document.getElementById('view'), {
    // Multisampling costs a software renderer about half its speed: off there unless asked for (aa=1).
    antialias: params.antialias ?? !webgl.software,
    background: params.background,
    interactive: params.ui,
  });
  const viewer = new Viewer(manifest, stage, params);
  await viewer.init();
  Object.assign(api, {
    viewer,
    frameCount: viewer.frameCount,
    fps: viewer.fps,
    setFrame: (k) => viewer.show(k),
    play: () => viewer.play(),
    pause: () => viewer.pause(),
    stats: () => viewer.stats(),
    setVisible: (name, on) => viewer.setVisible(name, on),
    setTrails: (on) => viewer.setTrails(on),
    setWireframe: (on) => viewer.setWireframe(on),
    setColoring: (mode) => viewer.setColoring(mode),
    coloring: () => viewer.coloring.state(),
    faceColors: (name) => viewer.coloring.faceColors(name),
    redraw: () => viewer.redraw(),
    measure: (seconds, options) => viewer.measure(seconds, options),
    webgl: () => stage.describeGL(),
  });
  if (params.ui) {
    new InfoPanel(viewer);
    new Controls(viewer);
  }
  document.getElementById('loading').hidden = true;
  if (viewer.frameCount === 0) throw new Error('the bake has no frames yet');
  if (params.coloring !== 'none') {
    const coloring = await viewer.setColoring(params.coloring);
    if (!coloring.ok) showMessage(coloring.error);
  }
  const first = await viewer.show(Math.min(params.frame, viewer.frameCount - 1));
  if (params.play && first.ok) viewer.play();
  return first;
}

api.ready = boot().catch((error) => {
  const message = String(error?.message ?? error);
  api.error = message;
  showFatal(message);
  return { ok: false, error: message };
});

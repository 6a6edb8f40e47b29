// URL parameters of the page (docs/viewer.md lists them). `ressort render` and the tests drive the page
// through these and through window.ressortViewer.

const number = (text) => {
  if (text === null || text.trim() === '') return undefined;
  const value = Number(text);
  return Number.isFinite(value) ? value : undefined;
};

const flag = (text, fallback) => {
  if (text === null) return fallback;
  return !['0', 'false', 'no', 'off'].includes(text.toLowerCase());
};

const vector = (text) => {
  if (!text) return undefined;
  const parts = text.split(',').map(Number);
  return parts.length === 3 && parts.every(Number.isFinite) ? parts : undefined;
};

/** Reads the page's options from `search` (location.search by default). */
export function readParams(search = window.location.search) {
  const q = new URLSearchParams(search);
  const ui = flag(q.get('ui'), true);
  return {
    ui, // false: canvas only (ressort render)
    play: flag(q.get('play'), ui), // start playing (default: with the UI on)
    loop: flag(q.get('loop'), true),
    speed: number(q.get('speed')) ?? 1,
    frame: Math.max(0, Math.floor(number(q.get('frame')) ?? 0)),
    trails: flag(q.get('trails'), true),
    trailLength: Math.max(2, Math.floor(number(q.get('trail')) ?? 45)),
    wireframe: flag(q.get('wireframe'), false),
    grid: flag(q.get('grid'), true),
    colliders: flag(q.get('colliders'), true),
    antialias: q.get('aa') === null ? undefined : flag(q.get('aa'), true), // default: on unless WebGL is software
    background: q.get('bg') || '#1f232a',
    hide: (q.get('hide') || '').split(',').filter(Boolean), // object names to hide
    coloring: q.get('color') || 'none', // soft bodies coloured by: none, stress or volume_ratio
    camera: {
      azimuth: number(q.get('azimuth')), // degrees about +y, 0 = looking from +z
      elevation: number(q.get('elevation')), // degrees above the horizon
      distance: number(q.get('distance')), // metres from the target
      target: vector(q.get('target')), // x,y,z
      fov: number(q.get('fov')), // vertical field of view, degrees
    },
  };
}

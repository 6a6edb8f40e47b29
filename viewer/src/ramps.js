// Colour ramps for per-tet fields, as 17 evenly spaced sRGB stops taken from matplotlib's tables and
// interpolated linearly between them in sRGB:
//   viridis   perceptually uniform and sequential (dark purple → yellow): a magnitude such as the stress;
//   coolwarm  Moreland's diverging map (blue → grey → red), perceptually balanced about its middle: a ratio
//             centred on 1 such as J (blue compressed, red stretched).

const hex = (stops) => stops.map((h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16) / 255));

export const RAMPS = {
  viridis: hex([
    '#440154', '#48186a', '#472d7b', '#424086', '#3b528b', '#33638d', '#2c728e', '#26828e', '#21918c',
    '#1fa088', '#28ae80', '#3fbc73', '#5ec962', '#84d44b', '#addc30', '#d8e219', '#fde725',
  ]),
  coolwarm: hex([
    '#3b4cc0', '#4e68d8', '#6282ea', '#779af7', '#8db0fe', '#a3c2fe', '#b9d0f9', '#ccd9ed', '#dddcdc',
    '#ecd3c5', '#f5c4ac', '#f7b093', '#f4987a', '#eb7d62', '#dd5f4b', '#ca3b37', '#b40426',
  ]),
};

/** The ramp's sRGB colour [r, g, b] (each 0..1) at `t` (clamped to 0..1). */
export function sampleRamp(ramp, t) {
  const x = Math.min(1, Math.max(0, t)) * (ramp.length - 1);
  const i = Math.min(ramp.length - 2, Math.floor(x));
  const f = x - i;
  const [a, b] = [ramp[i], ramp[i + 1]];
  return [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f, a[2] + (b[2] - a[2]) * f];
}

/** The ramp as a CSS linear-gradient from `direction`'s start (low values) to its end (high values). */
export function rampGradient(ramp, direction = 'to right') {
  const stops = ramp.map((c, i) => {
    const [r, g, b] = c.map((v) => Math.round(v * 255));
    return `rgb(${r}, ${g}, ${b}) ${((100 * i) / (ramp.length - 1)).toFixed(2)}%`;
  });
  return `linear-gradient(${direction}, ${stops.join(', ')})`;
}

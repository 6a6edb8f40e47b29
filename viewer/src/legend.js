// The colour legend of the soft bodies' colouring: the field's name and unit, the ramp as a bar with five
// ticks over the range it spans (fixed over the whole bake), the values the bake actually reaches, and notes.
// Pressures take one SI prefix for the whole legend (Pa, kPa, MPa, GPa: the largest that keeps the biggest
// value at 1 or more), so the ticks read as numbers of one unit.

import { rampGradient } from './ramps.js';

const PREFIXES = [
  [1e9, 'G'],
  [1e6, 'M'],
  [1e3, 'k'],
  [1, ''],
];

const TICKS = [0, 0.25, 0.5, 0.75, 1];

/** The unit and scale a legend shows values of `unit` in, given the largest magnitude among them. */
export function displayUnit(unit, magnitude) {
  if (unit !== 'Pa') return { unit, scale: 1 };
  const [scale, prefix] = PREFIXES.find(([s]) => magnitude >= s) ?? PREFIXES[PREFIXES.length - 1];
  return { unit: `${prefix}Pa`, scale };
}

/** Decimals that show a difference of `span` (in display units) to `digits` significant digits. */
function decimals(span, digits) {
  if (!(span > 0)) return 0;
  return Math.min(8, Math.max(0, digits - 1 - Math.floor(Math.log10(span))));
}

/** `value` with `digits` decimals; zero and the centre 1 of a ratio without trailing zeros. */
function formatNumber(value, digits) {
  if (value === 0) return '0';
  if (value === 1) return '1';
  return value.toFixed(digits);
}

/** A <div> of class `className` holding `text`. */
function div(className, text = '') {
  const node = document.createElement('div');
  node.className = className;
  node.textContent = text;
  return node;
}

export class Legend {
  constructor(element) {
    this.element = element;
    this.element.hidden = true;
  }

  /**
   * Shows the legend of `field` ({label, unit, range: [low, high], min, max, centre}) drawn with `ramp`.
   * `frames` / `frameCount`: the frames the range was taken over; `notes`: lines shown under it.
   */
  show(field, ramp, { frames, frameCount, notes = [] } = {}) {
    const [low, high] = field.range;
    const shown = displayUnit(field.unit, Math.max(Math.abs(low), Math.abs(high)));
    const span = (high - low) / shown.scale;
    const bar = div('legend-bar');
    bar.style.background = rampGradient(ramp);
    const ticks = div('legend-ticks');
    const step = decimals(span / 4, 2); // the ticks' step to two digits: '0 28 56 84 112', '0.912 0.956 1 …'
    for (const t of TICKS) {
      const centre = t === 0.5 && field.centre !== null && field.centre !== undefined;
      const tick = document.createElement('span');
      tick.textContent = formatNumber((centre ? field.centre : low + t * (high - low)) / shown.scale, step);
      tick.style.left = `${100 * t}%`;
      // Centred on its place on the bar; the end labels stay within the bar's ends.
      tick.style.transform = `translateX(${t === 0 ? 0 : t === 1 ? -100 : -50}%)`;
      ticks.append(tick);
    }
    const exact = decimals(span, 3); // the values the bake reaches, to three digits of the range
    const reached = [field.min, field.max].map((v) => formatNumber(v / shown.scale, exact)).join(' to ');
    const over =
      frames === frameCount ? `all ${frameCount} frames` : `${frames} of ${frameCount} frames (the others unreadable)`;
    this.element.replaceChildren(
      div('legend-title', shown.unit ? `${field.label} [${shown.unit}]` : field.label),
      bar,
      ticks,
      div('legend-range', `bake: ${reached}${shown.unit ? ` ${shown.unit}` : ''} over ${over}`),
      ...notes.map((text) => div('legend-note', text)),
    );
    this.element.hidden = false;
  }

  /** Shows the field's `label` and only `text` (a field with no finite value in the bake). */
  showNote(label, text) {
    this.element.replaceChildren(div('legend-title', label), div('legend-note', text));
    this.element.hidden = false;
  }

  hide() {
    this.element.hidden = true;
    this.element.replaceChildren();
  }

  /** The legend's text, line by line (the page's hook reads it), or null while it is hidden. */
  text() {
    return this.element.hidden ? null : this.element.innerText;
  }
}

// Colours: an object's css colour as rgba bytes, lighter and darker shades for lines and wireframes.

import * as THREE from 'three';

/** '#rrggbb' → [r, g, b, 255] (sRGB bytes, as the sprite shader writes them). */
export function rgbaBytes(css) {
  const c = new THREE.Color();
  c.setStyle(css, THREE.SRGBColorSpace);
  const srgb = c.getRGB(new THREE.Color(), THREE.SRGBColorSpace);
  return [Math.round(srgb.r * 255), Math.round(srgb.g * 255), Math.round(srgb.b * 255), 255];
}

/** The css colour mixed with white (amount > 0) or black (amount < 0). */
export function shade(css, amount) {
  const c = new THREE.Color(css);
  return c.lerp(new THREE.Color(amount > 0 ? 0xffffff : 0x000000), Math.abs(amount));
}

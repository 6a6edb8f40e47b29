// Round point sprites: per-point colour (rgba) and diameter (metres, in perspective), shaded like small spheres.

import * as THREE from 'three';

const vertexShader = /* glsl */ `
  attribute vec4 pointColor;
  attribute float pointSize;
  uniform float pixelScale;   // pixels per metre at one metre from the camera
  uniform float minPixels;    // never smaller than this on screen
  varying vec4 vColor;
  void main() {
    vec4 mv = modelViewMatrix * vec4(position, 1.0);
    gl_Position = projectionMatrix * mv;
    gl_PointSize = max(minPixels, pointSize * pixelScale / max(-mv.z, 1e-6));
    vColor = pointColor;
  }
`;

const fragmentShader = /* glsl */ `
  varying vec4 vColor;
  void main() {
    vec2 p = gl_PointCoord * 2.0 - 1.0;
    float r2 = dot(p, p);
    if (r2 > 1.0) discard;
    vec3 normal = vec3(p.x, -p.y, sqrt(1.0 - r2));
    float light = 0.45 + 0.55 * max(dot(normal, normalize(vec3(0.35, 0.6, 0.75))), 0.0);
    gl_FragColor = vec4(vColor.rgb * light, vColor.a);
  }
`;

/** The sprite material; `pixelScale` is updated by the stage on resize and fov change. */
export function spriteMaterial() {
  return new THREE.ShaderMaterial({
    uniforms: { pixelScale: { value: 500 }, minPixels: { value: 2 } },
    vertexShader,
    fragmentShader,
  });
}

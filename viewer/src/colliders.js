// Static colliders from the manifest. A plane (unit `normal`, `offset`: normal·x = offset) is drawn as a
// translucent square around the point of the plane nearest the scene's centre, sized to the scene's bounds;
// a sphere (`center`, `radius`), a box (`center`, `half_extents`, `rotation` as a quaternion x, y, z, w) and
// a capsule (segment `a`–`b`, `radius`) and a triangle mesh (`vertices` in the world, `triangles`) as shaded
// solids.

import * as THREE from 'three';
import { groundSize } from './stage.js';

const SOLID = { color: 0x8fa3bf, transparent: true, opacity: 0.55 };

/** A shaded solid for a sphere, box, capsule or mesh collider, or null for another kind. */
function createSolid(collider) {
  let geometry;
  const mesh = new THREE.Mesh(undefined, new THREE.MeshLambertMaterial(SOLID));
  if (collider.kind === 'sphere') {
    geometry = new THREE.SphereGeometry(collider.radius, 48, 24);
    mesh.position.set(...collider.center);
  } else if (collider.kind === 'box') {
    const [hx, hy, hz] = collider.half_extents;
    geometry = new THREE.BoxGeometry(2 * hx, 2 * hy, 2 * hz);
    mesh.position.set(...collider.center);
    mesh.quaternion.set(...collider.rotation);
  } else if (collider.kind === 'capsule') {
    const a = new THREE.Vector3(...collider.a);
    const b = new THREE.Vector3(...collider.b);
    const axis = b.clone().sub(a);
    geometry = new THREE.CapsuleGeometry(collider.radius, axis.length(), 8, 32); // along +y
    mesh.position.copy(a.clone().add(b).multiplyScalar(0.5));
    if (axis.lengthSq() > 0) mesh.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), axis.normalize());
  } else if (collider.kind === 'mesh') {
    geometry = new THREE.BufferGeometry();
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(collider.vertices.flat(), 3));
    geometry.setIndex(collider.triangles.flat());
    geometry.computeVertexNormals();
  } else {
    return null;
  }
  mesh.geometry = geometry;
  mesh.name = collider.name;
  return mesh;
}

/**
 * The pose of a keyframed collider at time `t`: `motion` is the manifest's `[time, [x, y, z], [α, β, γ]]` keys
 * (translation, rotation in degrees), linear between them and held before the first and after the last (as
 * the engine keyframes them). Returns the translation and the rotation `Rz(γ) Ry(β) Rx(α)`.
 */
export function poseAt(motion, t) {
  const lerp = (slot) => {
    if (t <= motion[0][0]) return motion[0][slot];
    for (let k = 1; k < motion.length; k++) {
      if (t < motion[k][0]) {
        const s = (t - motion[k - 1][0]) / (motion[k][0] - motion[k - 1][0]);
        return motion[k - 1][slot].map((a, i) => a + s * (motion[k][slot][i] - a));
      }
    }
    return motion[motion.length - 1][slot];
  };
  const [a, b, c] = lerp(2).map((degrees) => (degrees * Math.PI) / 180);
  return {
    translation: new THREE.Vector3(...lerp(1)),
    rotation: new THREE.Quaternion().setFromEuler(new THREE.Euler(a, b, c, 'ZYX')), // Rz Ry Rx
  };
}

/** The scene object of one collider (placed at time 0), or null for a shape this page cannot draw yet. */
export function createCollider(collider, bounds) {
  const object = createUnmoved(collider, bounds);
  if (object && collider.motion && collider.motion.length) {
    object.userData.base = { position: object.position.clone(), quaternion: object.quaternion.clone() };
    object.userData.motion = collider.motion;
    object.userData.pivot = new THREE.Vector3(...(collider.pivot ?? [0, 0, 0]));
    moveCollider(object, 0);
  }
  return object;
}

/** Puts a keyframed collider where it is at time `t`: `x = R (p − c) + c + T` (a static one stays). */
export function moveCollider(object, t) {
  const { motion, base, pivot } = object.userData;
  if (!motion) return;
  const { translation, rotation } = poseAt(motion, t);
  object.quaternion.copy(rotation).multiply(base.quaternion);
  object.position.copy(base.position).sub(pivot).applyQuaternion(rotation).add(pivot).add(translation);
}

function createUnmoved(collider, bounds) {
  if (collider.kind !== 'plane') return createSolid(collider);
  const normal = new THREE.Vector3(...collider.normal).normalize();
  const min = new THREE.Vector3(...bounds.min);
  const max = new THREE.Vector3(...bounds.max);
  const centre = min.clone().add(max).multiplyScalar(0.5);
  const size = groundSize(bounds);
  const onPlane = centre.clone().addScaledVector(normal, collider.offset - normal.dot(centre));
  const quad = new THREE.Mesh(
    new THREE.PlaneGeometry(size, size),
    new THREE.MeshBasicMaterial({
      color: 0x8fa3bf,
      transparent: true,
      opacity: 0.1,
      side: THREE.DoubleSide,
      depthWrite: false,
    }),
  );
  quad.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), normal); // PlaneGeometry faces +z
  quad.position.copy(onPlane);
  quad.renderOrder = -2;
  quad.name = collider.name;
  return quad;
}

/** The height of a y-up ground plane among the colliders (where the grid goes), or undefined. */
export function groundHeight(colliders) {
  const ground = colliders.find(
    (c) => c.kind === 'plane' && Math.abs(c.normal[1]) > 0.999 && Math.abs(c.normal[0]) + Math.abs(c.normal[2]) < 1e-3,
  );
  return ground ? ground.offset / ground.normal[1] : undefined;
}

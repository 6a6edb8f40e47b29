//! Points (particles, spring networks, cloths, soft bodies' vertices) against rigid bodies, both ways: after
//! the bodies' contacts and joints are solved, each point closer to a body's surface than its thickness is
//! put back on it and the two exchange an impulse, so a cloth dropped on a light box tips it and a heavy
//! ball stretches the hammock it falls in.
//!
//! For a point of inverse mass `w` (0 when pinned) at the body's surface point `c`, outward normal `n`, lever
//! arm `r = c − x_b`, and the velocity relative to the body's material there `v_rel = v − (v_b + ω_b × r)`:
//!
//! ```text
//! x ← x + s d n,  x_b ← x_b − (1 − s) d n            the overlap d = thickness − distance shared as the
//!                                                     inverse masses, s = w / (w + 1/M): a cloth point on
//!                                                     a crate moves, a pinned point moves the body
//! v_rel·n < 0:  j_n = −(1 + e) v_rel·n / k_n          the inelastic (e = 0) or bouncing impact of two bodies,
//!               k_d = w + 1/M + (r × d)·I_w⁻¹(r × d)    the point and the body, along d = n
//!               j_t = −min(|v_t| / k_t, μ j_n)          Coulomb's cone on the tangential slip v_t (d = t)
//! v ← v + w J,  P_b ← P_b − J,  L_b ← L_b − r × J     J = j_n n + j_t t: equal and opposite, momentum kept
//! ```
//! A point that a body presses into a collider it rests on (within its thickness and a millimetre of the
//! collider's surface, the body's push against the collider's normal) cannot give way: it takes the body's
//! push-out and impulse as a pinned point does, along the collider's normal (the depth measured along it),
//! so a plate on a tablecloth on a table stands on the cloth and the cloth's friction acts on it. Otherwise
//! the plate would push the light points into the table (which puts them back inside the plate) and sink
//! through; and a point entering under its rim would shove it along the rim's slanted normal, not lift it.
//!
//! Points are taken in index order and bodies in index order, each body's velocity updated after each point,
//! so a run is the same on any number of threads. Fixed and kinematic bodies have no inverse mass: they
//! push points as colliders do (a kinematic body with its keyframes' velocity). Friction is the body's, or
//! `√(μ_point μ_body)` when the point's object has its own; restitution is the body's. A sleeping body that a
//! point touches wakes with its island (the World wakes it), so a cloth landing on a sleeping crate moves it.

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::Pose;

use crate::collide::Collider;
use crate::math::{DMat3, DVec3, Real};
use crate::rigid::contact::shape_pose;
use crate::rigid::RigidBodies;
use crate::state::{Bodies, Points};

use super::ContactProperties;

/// Below this distance from the surface a point takes the surface's normal rather than its direction to
/// the surface point [m].
const ON_SURFACE: Real = 1e-9;

/// How far beyond its thickness from a collider's surface a point still rests on the collider [m].
const RESTING_REACH: Real = 1e-3;

/// Whether point `i` is held on body `b` (`held` in point order): the body does not push it out.
fn held_on(held: &[super::BodyPin], i: usize, b: usize) -> bool {
    held.binary_search_by_key(&i, |p| p.point).is_ok_and(|k| held[k].body == b)
}

/// The outward normal of the first collider that the point at `x` rests on and that a body pushing it along
/// `push` presses it into, if any.
fn held_by_a_collider(colliders: &[Collider], x: DVec3, thickness: Real, push: DVec3) -> Option<DVec3> {
    colliders.iter().find_map(|c| {
        let (distance, normal) = c.distance(x);
        (distance < thickness + RESTING_REACH && normal.dot(push) < -0.5).then_some(normal)
    })
}

/// One body as the points see it over a substep.
struct Side {
    pose: Pose,
    aabb: Aabb,
    inverse_mass: Real,
    inverse_inertia: DMat3,
    velocity: DVec3,
    angular_velocity: DVec3,
}

/// Every point against every body (module documentation); `moving` holds the kinematic bodies' velocities,
/// `colliders` what points may rest on, `held` the points held on bodies. Returns the bodies that points touched, ascending.
pub(super) fn push_points_out_of_bodies(
    points: &mut Points,
    masses: &[Real],
    contact: &ContactProperties,
    (bodies, state, moving): (&RigidBodies, &mut Bodies, &[(DVec3, DVec3)]),
    colliders: &[Collider],
    held: &[super::BodyPin],
) -> Vec<usize> {
    let mut touched = Vec::new();
    if points.x.is_empty() || bodies.is_empty() {
        return touched;
    }
    let reach = contact.thickness.iter().copied().fold(0.0, Real::max);
    let velocities = bodies.velocities(state, moving);
    for (b, (body, &(velocity, angular_velocity))) in bodies.bodies.iter().zip(&velocities).enumerate() {
        let pose = shape_pose(bodies, state, b);
        let inverse_inertia = body.world_inverse_inertia(state.q[b]);
        let mut side = Side {
            aabb: body.collision_shape.compute_aabb(&pose).loosened(reach),
            pose,
            inverse_mass: body.inverse_mass(),
            inverse_inertia,
            velocity,
            angular_velocity,
        };
        let centre = state.x[b];
        for i in 0..points.x.len() {
            let x = points.x[i];
            if !side.aabb.contains_local_point(x) || held_on(held, i, b) {
                continue;
            }
            let thickness = contact.thickness.get(i).copied().unwrap_or(0.0);
            let projection = body.collision_shape.project_point(&side.pose, x, false);
            let offset = x - projection.point;
            let distance = offset.length();
            let signed = if projection.is_inside { -distance } else { distance };
            if signed >= thickness {
                continue;
            }
            let outward = if distance > ON_SURFACE {
                if projection.is_inside {
                    -offset / distance
                } else {
                    offset / distance
                }
            } else {
                (x - centre).normalize_or(DVec3::Y)
            };
            let mut depth = thickness - signed;
            // A point held by a collider pushes the body straight off that collider (a plate's rim passing
            // over cloth points is lifted, not shoved along), by the depth along that direction.
            let held = held_by_a_collider(colliders, x, thickness, outward);
            let normal = match held {
                Some(support) => {
                    depth *= -outward.dot(support);
                    -support
                }
                None => outward,
            };
            let pinned = contact.pinned.get(i).copied().unwrap_or(false) || held.is_some();
            let point_inverse_mass = if pinned { 0.0 } else { masses.get(i).map_or(0.0, |m| 1.0 / m) };
            let weights = point_inverse_mass + side.inverse_mass;
            if weights > 0.0 {
                let overlap = depth * normal;
                let share = point_inverse_mass / weights;
                points.x[i] += share * overlap;
                let shift = (1.0 - share) * overlap;
                state.x[b] -= shift;
                side.pose.translation -= shift;
            }
            let own = contact.friction.get(i).copied().flatten();
            let mu = own.map_or(body.friction, |own| (own * body.friction).sqrt());
            let arm = projection.point - centre;
            let impulse = exchange(&side, arm, normal, points.v[i], point_inverse_mass, mu, body.restitution);
            points.v[i] += point_inverse_mass * impulse;
            if body.is_dynamic() {
                state.p[b] -= impulse;
                state.l[b] -= arm.cross(impulse);
                side.velocity -= side.inverse_mass * impulse;
                side.angular_velocity -= side.inverse_inertia * arm.cross(impulse);
            }
            if touched.last() != Some(&b) {
                touched.push(b);
            }
        }
    }
    touched
}

/// The impulse on a point of inverse mass `w` and velocity `v` touching `side` at arm `r` with outward
/// normal `n` (module documentation); zero when the point leaves the surface.
fn exchange(side: &Side, r: DVec3, n: DVec3, v: DVec3, w: Real, mu: Real, e: Real) -> DVec3 {
    let relative = v - (side.velocity + side.angular_velocity.cross(r));
    let approach = relative.dot(n);
    if approach >= 0.0 {
        return DVec3::ZERO;
    }
    let inverse_mass = |d: DVec3| {
        let turn = r.cross(d);
        w + side.inverse_mass + turn.dot(side.inverse_inertia * turn)
    };
    let k_n = inverse_mass(n);
    if k_n <= 0.0 {
        return DVec3::ZERO;
    }
    let normal_impulse = -(1.0 + e) * approach / k_n;
    let slip = relative - approach * n;
    let speed = slip.length();
    let mut impulse = normal_impulse * n;
    if speed > 0.0 {
        let t = slip / speed;
        let k_t = inverse_mass(t);
        impulse -= (speed / k_t).min(mu * normal_impulse) * t;
    }
    impulse
}

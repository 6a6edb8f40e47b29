//! Which bodies touch which, and where: found at the start of each substep, before the free motion, so the
//! solver can keep the motion of the step from closing a gap it has not yet closed (speculative contacts).
//!
//! * **Broad phase**: each body's bounding box at its pose, grown by its speculative distance, sorted by
//!   its lowest x and swept (sweep and prune); every body against every collider's box.
//! * **Narrow phase**: parry3d-f64's contact manifolds of each candidate pair, within the pair's
//!   speculative distance `d = SPECULATIVE_DISTANCE + h (|v_a| + |v_b| + |ω_a| r_a + |ω_b| r_b)`, so a body
//!   that would cross a thin wall within the step (a 2 cm ball at 100 m/s against a 1 cm wall) meets it as a
//!   contact at a positive distance and the solver stops it there.
//!
//! Pairs are taken in ascending order of their indices and each manifold's points in parry's order: the same
//! state gives the same contacts in the same order, on any number of threads.

use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use parry3d_f64::math::Pose;
use parry3d_f64::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use parry3d_f64::shape::SharedShape;

use super::dynamics::RigidBodies;
use crate::math::{DQuat, DVec3, Real};
use crate::state::Bodies;

/// Every pair is looked at within this distance at least [m].
pub const SPECULATIVE_DISTANCE: Real = 0.02;

/// What a body touches: another body or a collider.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Other {
    Body(usize),
    Collider(usize),
}

/// The identity of a contact point from one substep to the next: the pair and the shapes' features (for
/// warm starting the solver with the impulses it found last time).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ContactKey {
    pub other: Other,
    pub body: usize,
    pub features: [u32; 4],
}

/// One contact point between body `body` and `other`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    pub key: ContactKey,
    /// Unit normal from `other` to `body` (the direction that pushes `body` out).
    pub normal: DVec3,
    /// The point on `other`, in its shape frame, and on `body`, in its shape frame.
    pub local_other: DVec3,
    pub local_body: DVec3,
    /// The midpoint of the two points in the world at detection, where the impulses act [m].
    pub anchor: DVec3,
    /// Signed distance between the two points along the normal at detection [m] (negative: overlapping).
    pub separation: Real,
    /// Relative normal velocity at detection [m/s] (negative: approaching), for restitution.
    pub approach: Real,
    pub friction: Real,
    pub restitution: Real,
}

/// A collider as a body sees it: its parry shape placed in the collider's frame, its material.
#[derive(Clone)]
pub struct ColliderGeometry {
    pub shape: SharedShape,
    /// The shape's place in the collider's frame.
    pub local: Pose,
    pub friction: Real,
    pub restitution: Real,
}

impl std::fmt::Debug for ColliderGeometry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "ColliderGeometry({:?}, friction {}, restitution {})",
            self.shape.shape_type(),
            self.friction,
            self.restitution
        )
    }
}

/// A collider's poses over the substep (the frame it moves rigidly by, at the start and at the end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ColliderPoses {
    pub start: Pose,
    pub end: Pose,
}

impl ColliderPoses {
    pub const STILL: Self = Self { start: Pose::IDENTITY, end: Pose::IDENTITY };

    /// The velocity of the collider's material at world point `x` over a step of `h` (0 when still).
    pub fn velocity_at(&self, x: DVec3, h: Real) -> DVec3 {
        if self.start == self.end || h <= 0.0 {
            return DVec3::ZERO;
        }
        (x - self.start.transform_point(self.end.inverse_transform_point(x))) / h
    }
}

/// The parry pose of a body's shape for the state `(x, q)`.
pub fn shape_pose(bodies: &RigidBodies, state: &Bodies, i: usize) -> Pose {
    let (position, orientation): (DVec3, DQuat) = bodies.bodies[i].shape_pose(state.x[i], state.q[i]);
    Pose::from_parts(position, orientation)
}

/// Combined Coulomb coefficient of two materials: `sqrt(μ₁ μ₂)` (as for points on colliders).
pub fn mix_friction(a: Real, b: Real) -> Real {
    (a * b).sqrt()
}

/// Combined restitution of two materials: the larger.
pub fn mix_restitution(a: Real, b: Real) -> Real {
    a.max(b)
}

/// How far a body may move relative to anything within a step of `h` (its speculative reach) [m].
fn reach(bodies: &RigidBodies, velocity: (DVec3, DVec3), i: usize, h: Real) -> Real {
    let radius = bodies.bodies[i].collision_shape.compute_local_bounding_sphere().radius();
    h * (velocity.0.length() + velocity.1.length() * radius)
}

/// The contact finder, with the buffers it reuses from substep to substep.
#[derive(Default)]
pub struct ContactFinder {
    manifolds: Vec<ContactManifold<(), ()>>,
    /// The pairs of bodies whose boxes overlap, ascending.
    pairs: Vec<(usize, usize)>,
    /// Pairs of bodies that never collide (joined by a joint), lower index first.
    pub ignored: std::collections::BTreeSet<(usize, usize)>,
}

impl ContactFinder {
    /// Every contact point of the bodies with each other and with the colliders, at the state's poses and
    /// the colliders' `start` poses, for a substep of `h`; `velocities` holds every body's velocity and
    /// angular velocity ([`RigidBodies::velocities`]). The pairs of the bodies `asleep` says sleep
    /// ([`super::sleep`]) with each other, with fixed bodies and with still colliders are skipped.
    #[allow(clippy::too_many_arguments)]
    pub fn find(
        &mut self,
        bodies: &RigidBodies,
        state: &Bodies,
        velocities: &[(DVec3, DVec3)],
        colliders: &[ColliderGeometry],
        collider_poses: &[ColliderPoses],
        asleep: &[bool],
        h: Real,
    ) -> Vec<ContactPoint> {
        let is_asleep = |b: usize| asleep.get(b).copied().unwrap_or(false);
        let n = bodies.len();
        let poses: Vec<Pose> = (0..n).map(|i| shape_pose(bodies, state, i)).collect();
        let reaches: Vec<Real> = (0..n).map(|i| reach(bodies, velocities[i], i, h)).collect();
        let boxes: Vec<Aabb> = (0..n)
            .map(|i| {
                bodies.bodies[i].collision_shape.compute_aabb(&poses[i]).loosened(reaches[i] + SPECULATIVE_DISTANCE)
            })
            .collect();
        self.broad_phase(bodies, &boxes, is_asleep);
        // The colliders first: a pile is solved from the ground up.
        let mut contacts = Vec::new();
        for (k, collider) in colliders.iter().enumerate() {
            let placed = collider_poses.get(k).copied().unwrap_or(ColliderPoses::STILL);
            let pose = placed.start * collider.local;
            let collider_box = collider.shape.compute_aabb(&pose);
            let still = placed.start == placed.end;
            let awake = |b: usize| !(still && is_asleep(b));
            for b in (0..n).filter(|&b| bodies.bodies[b].is_dynamic() && awake(b) && boxes[b].intersects(&collider_box))
            {
                let body = &bodies.bodies[b];
                let context = PairContext {
                    other: Other::Collider(k),
                    body: b,
                    other_shape: &collider.shape,
                    other_pose: pose,
                    body_pose: poses[b],
                    prediction: reaches[b] + SPECULATIVE_DISTANCE,
                    friction: mix_friction(collider.friction, body.friction),
                    restitution: mix_restitution(collider.restitution, body.restitution),
                };
                self.pair(bodies, state, velocities, &context, |x| placed.velocity_at(x, h), &mut contacts);
            }
        }
        let pairs = std::mem::take(&mut self.pairs);
        for &(a, b) in &pairs {
            let (body_a, body_b) = (&bodies.bodies[a], &bodies.bodies[b]);
            let context = PairContext {
                other: Other::Body(a),
                body: b,
                other_shape: &body_a.collision_shape,
                other_pose: poses[a],
                body_pose: poses[b],
                prediction: reaches[a] + reaches[b] + SPECULATIVE_DISTANCE,
                friction: mix_friction(body_a.friction, body_b.friction),
                restitution: mix_restitution(body_a.restitution, body_b.restitution),
            };
            self.pair(
                bodies,
                state,
                velocities,
                &context,
                |x| velocities[a].0 + velocities[a].1.cross(x - state.x[a]),
                &mut contacts,
            );
        }
        self.pairs = pairs;
        contacts
    }

    /// Sweep and prune on x: the pairs of overlapping boxes with at least one dynamic body, ascending.
    fn broad_phase(&mut self, bodies: &RigidBodies, boxes: &[Aabb], is_asleep: impl Fn(usize) -> bool) {
        self.pairs.clear();
        let mut order: Vec<usize> = (0..boxes.len()).collect();
        order.sort_by(|&i, &j| boxes[i].mins.x.total_cmp(&boxes[j].mins.x).then(i.cmp(&j)));
        for (k, &i) in order.iter().enumerate() {
            for &j in &order[k + 1..] {
                if boxes[j].mins.x > boxes[i].maxs.x {
                    break;
                }
                // A pair needs a dynamic body, and one that is awake or kinematic (which may wake a sleeper).
                let active = |k: usize| match bodies.bodies[k].motion {
                    super::BodyMotion::Dynamic => !is_asleep(k),
                    super::BodyMotion::Kinematic => true,
                    super::BodyMotion::Fixed => false,
                };
                let dynamic = bodies.bodies[i].is_dynamic() || bodies.bodies[j].is_dynamic();
                let wanted = dynamic && (active(i) || active(j));
                if wanted && boxes[i].intersects(&boxes[j]) && !self.ignored.contains(&(i.min(j), i.max(j))) {
                    self.pairs.push((i.min(j), i.max(j)));
                }
            }
        }
        self.pairs.sort_unstable();
    }

    /// The manifolds of one pair, appended to `contacts`; `other_velocity` gives the velocity of the other's
    /// material at a world point.
    fn pair(
        &mut self,
        bodies: &RigidBodies,
        state: &Bodies,
        velocities: &[(DVec3, DVec3)],
        c: &PairContext<'_>,
        other_velocity: impl Fn(DVec3) -> DVec3,
        contacts: &mut Vec<ContactPoint>,
    ) {
        let body = &bodies.bodies[c.body];
        let mut patches: Vec<(DVec3, Vec<Candidate>)> = Vec::new();
        if let (Some(plane), Some(vertices)) = (c.other_shape.as_halfspace(), corners(&body.collision_shape)) {
            // A polyhedron on a plane: every corner within reach, not only the lowest feature, so a box that
            // lands on one corner and turns onto a face within the step meets the plane with each corner.
            let normal = c.other_pose.rotation * plane.normal;
            let origin = c.other_pose.translation;
            let near = vertices.iter().enumerate().filter_map(|(k, &v)| {
                let world = c.body_pose.transform_point(v);
                let dist = normal.dot(world - origin);
                (dist < c.prediction).then(|| Candidate {
                    local_other: c.other_pose.inverse_transform_point(world - dist * normal),
                    local_body: v,
                    dist,
                    features: [0, 0, 0, k as u32],
                })
            });
            patches.push((normal, near.collect()));
        } else {
            let pose12 = c.other_pose.inv_mul(&c.body_pose);
            self.manifolds.clear();
            let mut workspace = None;
            let found = DefaultQueryDispatcher.contact_manifolds(
                &pose12,
                c.other_shape.as_ref(),
                body.collision_shape.as_ref(),
                c.prediction,
                &mut self.manifolds,
                &mut workspace,
            );
            if found.is_err() {
                return;
            }
            for manifold in &self.manifolds {
                // A sub-shape's manifold (a part of a compound) has its points and normal in the part's frame.
                let (sub1, sub2) = manifold.subshape_poses.as_ref().map_or((Pose::IDENTITY, Pose::IDENTITY), |p| {
                    (p.pos1.unwrap_or(Pose::IDENTITY), p.pos2.unwrap_or(Pose::IDENTITY))
                });
                let normal = c.other_pose.rotation * (sub1.rotation * manifold.local_n1);
                let points = manifold.points.iter().map(|point| Candidate {
                    local_other: sub1.transform_point(point.local_p1),
                    local_body: sub2.transform_point(point.local_p2),
                    dist: point.dist,
                    features: [manifold.subshape1, manifold.subshape2, point.fid1.0, point.fid2.0],
                });
                patches.push((normal, points.collect()));
            }
        }
        for (normal, candidates) in patches {
            if !normal.is_finite() || normal.length_squared() < 0.5 {
                continue;
            }
            for k in four_spread(&candidates, c.body_pose.rotation.inverse() * normal) {
                let point = &candidates[k];
                let world_body = c.body_pose.transform_point(point.local_body);
                let world_other = c.other_pose.transform_point(point.local_other);
                let (v, w) = velocities[c.body];
                let v_body = v + w.cross(world_body - state.x[c.body]);
                let approach = normal.dot(v_body - other_velocity(world_body));
                contacts.push(ContactPoint {
                    key: ContactKey { other: c.other, body: c.body, features: point.features },
                    normal,
                    local_other: point.local_other,
                    local_body: point.local_body,
                    anchor: 0.5 * (world_body + world_other),
                    separation: point.dist,
                    approach,
                    friction: c.friction,
                    restitution: c.restitution,
                });
            }
        }
    }
}

/// A contact point before it is kept: where it is on each side (shape frames), how far apart, which features.
struct Candidate {
    local_other: DVec3,
    local_body: DVec3,
    dist: Real,
    features: [u32; 4],
}

/// The corners of a polyhedral shape (a box, a hull), in its frame; `None` for round shapes.
fn corners(shape: &SharedShape) -> Option<Vec<DVec3>> {
    if let Some(cuboid) = shape.as_cuboid() {
        let h = cuboid.half_extents;
        return Some(
            (0..8).map(|k| DVec3::new(h.x, h.y, h.z) * DVec3::new(sign(k, 0), sign(k, 1), sign(k, 2))).collect(),
        );
    }
    shape.as_convex_polyhedron().map(|hull| hull.points().to_vec())
}

fn sign(k: usize, bit: usize) -> Real {
    if k >> bit & 1 == 1 {
        1.0
    } else {
        -1.0
    }
}

/// The indices (ascending) of at most four points of a manifold that span its contact patch, seen along the
/// normal: of the points that project to nearly the same place only the deepest counts (a thin box lying
/// flat has a near and a far corner over each place; a face-on-face clip of two boxes names some corners
/// twice), then the deepest, the one farthest from it, the one making the largest triangle with them, and the
/// one farthest outside that triangle. Four well-spread points carry the same load with a solve that
/// converges faster and keeps its warm start from one substep to the next.
fn four_spread(points: &[Candidate], normal: DVec3) -> Vec<usize> {
    if points.len() <= 4 {
        return (0..points.len()).collect();
    }
    let projected = |k: usize| points[k].local_body - points[k].local_body.dot(normal) * normal;
    let mut by_depth: Vec<usize> = (0..points.len()).collect();
    by_depth.sort_by(|&a, &b| points[a].dist.total_cmp(&points[b].dist).then(a.cmp(&b)));
    let span = by_depth.iter().map(|&k| (projected(k) - projected(by_depth[0])).length()).fold(0.0, Real::max);
    let mut distinct: Vec<usize> = Vec::new();
    for &k in &by_depth {
        if distinct.iter().all(|&d| (projected(d) - projected(k)).length() > MERGE_FRACTION * span) {
            distinct.push(k);
        }
    }
    if distinct.len() <= 4 {
        distinct.sort_unstable();
        return distinct;
    }
    let x: Vec<DVec3> = distinct.iter().map(|&k| projected(k)).collect();
    let area = |a: usize, b: usize, c: usize| (x[b] - x[a]).cross(x[c] - x[a]).dot(normal);
    let argmax =
        |score: &dyn Fn(usize) -> Real| (0..x.len()).fold(0, |best, k| if score(k) > score(best) { k } else { best });
    let first = 0; // the deepest
    let second = argmax(&|k| (x[k] - x[first]).length_squared());
    let third = argmax(&|k| area(first, second, k).abs());
    let orientation = area(first, second, third).signum();
    let outside = |k: usize| {
        let edges = [area(first, second, k), area(second, third, k), area(third, first, k)];
        edges.iter().map(|a| -a * orientation).fold(Real::NEG_INFINITY, Real::max)
    };
    let fourth = argmax(&outside);
    let mut kept: Vec<usize> = [first, second, third, fourth].map(|k| distinct[k]).to_vec();
    kept.sort_unstable();
    kept.dedup();
    kept
}

/// Points of a patch closer than this fraction of the patch's span, seen along the normal, are one place.
const MERGE_FRACTION: Real = 0.05;

/// What a pair's manifolds need to know of it.
struct PairContext<'a> {
    other: Other,
    body: usize,
    other_shape: &'a SharedShape,
    other_pose: Pose,
    body_pose: Pose,
    prediction: Real,
    friction: Real,
    restitution: Real,
}

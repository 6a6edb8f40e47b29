//! A collider (any [`ColliderShape`], triangle meshes included), static or keyframed, with restitution and
//! Coulomb friction.
//!
//! Applied after each integrator call (contacts are frozen during the call, which keeps the right-hand
//! side smooth across Runge–Kutta stages). For a point that ended inside, with `φ` the shape's signed
//! distance minus the point's collision thickness and `n` the shape's outward normal there:
//!
//! Its friction is the collider's, or `sqrt(μ_point · μ_collider)` when the point's object has a
//! coefficient of its own.
//!
//! ```text
//! x ← x − φ n                                 projected onto the surface
//! v_n = v·n < 0:  v ← v_t + (−e v_n) n        restitution e on the approaching normal velocity
//!                 v_t ← v_t · max(0, 1 − μ (1 + e)|v_n| / |v_t|)
//! ```
//! The friction line is Coulomb's law for the impulse `(1 + e) m |v_n|` of the normal response: it removes
//! at most `μ` times that impulse from the tangential momentum, and sticks the point when that is enough.
//! The slide of the step that friction removed from the velocity is taken back from the position too,
//! `x ← x − Δt (1 − keep) v_t`, so static friction holds a point in place at any step size.
//!
//! A keyframed collider moves rigidly ([`ColliderMotion`]): the shape is evaluated at the shape's point
//! found at `x`, normals are turned back to the world, and the response above acts on the velocity relative
//! to the surface's there (a moving floor carries what rests on it, a turntable turns it, a paddle that hits
//! a point gives it its own velocity plus the restitution of the approach). [`Collider::move_over`] sets the
//! poses of a step: at its start (where the point was, for the approach and the crossing test) and at its end.

use super::motion::{ColliderMotion, Pose};
use super::shape::ColliderShape;
use crate::math::{DVec3, Real};
use crate::state::State;
use crate::world::ContactProperties;

/// A static or keyframed collider.
#[derive(Clone, Debug, PartialEq)]
pub struct Collider {
    pub name: String,
    /// The shape where its motion has not moved it.
    pub shape: ColliderShape,
    /// Coulomb coefficient μ ≥ 0.
    pub friction: Real,
    /// Restitution e ∈ [0, 1].
    pub restitution: Real,
    /// The keyframed motion (none: static).
    pub motion: ColliderMotion,
    /// The poses at the start and at the end of the current step, and the step's length.
    start: Pose,
    end: Pose,
    step: Real,
}

/// How far off a mesh's face a point with no thickness is put back [m].
const SURFACE_GAP: Real = 1e-9;

/// Steps of the push-out along the approach normal (each closes the remaining gap; convex shapes converge
/// in a few).
const APPROACH_ITERATIONS: usize = 8;

impl Collider {
    /// A static collider.
    pub fn new(name: &str, shape: ColliderShape, friction: Real, restitution: Real) -> Self {
        Self {
            name: name.into(),
            shape,
            friction,
            restitution,
            motion: ColliderMotion::default(),
            start: Pose::IDENTITY,
            end: Pose::IDENTITY,
            step: 0.0,
        }
    }

    /// The collider moved by `motion`, placed at its time 0.
    pub fn with_motion(mut self, motion: ColliderMotion) -> Self {
        self.motion = motion;
        self.move_over(0.0, 0.0);
        self
    }

    /// A plane `n·x = offset` (unit `normal`) with the given coefficients.
    pub fn plane(name: &str, normal: DVec3, offset: Real, friction: Real, restitution: Real) -> Self {
        Self::new(name, ColliderShape::Plane { normal, offset }, friction, restitution)
    }

    /// Whether the collider has a motion.
    pub fn is_moving(&self) -> bool {
        !self.motion.is_static()
    }

    /// Whether the response needs where a point started the step ([`Collider::respond_from`]): for every
    /// shape but a plane, whose normal is the same everywhere.
    pub fn uses_step_start(&self) -> bool {
        !matches!(self.shape, ColliderShape::Plane { .. })
    }

    /// Places the collider for a step from `t0` to `t1`: its poses at both ends.
    pub fn move_over(&mut self, t0: Real, t1: Real) {
        if !self.is_moving() {
            return;
        }
        (self.start, self.end, self.step) = (self.motion.pose(t0), self.motion.pose(t1), t1 - t0);
    }

    /// The poses of the current step as parry poses (for rigid bodies' contacts); still for a static one.
    pub fn parry_poses(&self) -> crate::rigid::contact::ColliderPoses {
        use parry3d_f64::math::Pose as ParryPose;
        let convert = |pose: &Pose| {
            ParryPose::from_parts(pose.pivot + pose.translation - pose.rotation * pose.pivot, pose.rotation)
        };
        if self.is_moving() {
            crate::rigid::contact::ColliderPoses { start: convert(&self.start), end: convert(&self.end) }
        } else {
            crate::rigid::contact::ColliderPoses::STILL
        }
    }

    /// The pose at the end of the current step.
    pub fn pose(&self) -> Pose {
        self.end
    }

    /// The velocity of the collider's surface at `x` over the current step (module documentation of
    /// [`ColliderMotion`]); the translation's rate for a step of no length.
    pub fn surface_velocity(&self, x: DVec3) -> DVec3 {
        if !self.is_moving() {
            DVec3::ZERO
        } else if self.step > 0.0 {
            (x - self.start.to_world(self.end.to_shape(x))) / self.step
        } else {
            self.motion.translation_rate(0.0)
        }
    }

    /// `(φ(x), n(x))` of the shape where it is at the end of the current step.
    pub fn distance(&self, x: DVec3) -> (Real, DVec3) {
        if !self.is_moving() {
            return self.shape.distance(x);
        }
        let (phi, n) = self.shape.distance(self.end.to_shape(x));
        (phi, self.end.rotation * n)
    }

    /// Pushes every free point that is inside (closer than its thickness) back to the surface and applies
    /// the velocity response, after a step of `dt`. Returns whether any point was touched.
    /// `start` holds the points' positions at the start of the step, when known: a point that entered a
    /// curved or cornered shape is pushed back out the way it came (see [`Collider::respond_from`]).
    pub fn project(&self, state: &mut State, start: Option<&[DVec3]>, contact: &ContactProperties, dt: Real) -> bool {
        let mut touched = false;
        for (i, (x, v)) in state.points.x.iter_mut().zip(state.points.v.iter_mut()).enumerate() {
            if contact.pinned.get(i).copied().unwrap_or(false) {
                continue;
            }
            let thickness = contact.thickness.get(i).copied().unwrap_or(0.0);
            let mu =
                contact.friction.get(i).copied().flatten().map_or(self.friction, |own| (own * self.friction).sqrt());
            let from = start.and_then(|s| s.get(i).copied());
            touched |= self.respond_from(x, v, from, thickness, mu, self.restitution, dt);
        }
        touched
    }

    /// The point of the surface nearest to `x`.
    pub fn closest_point(&self, x: DVec3) -> DVec3 {
        if !self.is_moving() {
            return self.shape.closest_point(x);
        }
        self.end.to_world(self.shape.closest_point(self.end.to_shape(x)))
    }

    /// Whether a point that moved from `from` (at the start of the step) to `x` went through a face of a
    /// mesh collider from outside (always false for the other shapes: a point ends inside them or missed them).
    pub fn went_through(&self, from: DVec3, x: DVec3) -> bool {
        match &self.shape {
            ColliderShape::Mesh(mesh) => {
                let from = self.start.to_shape(from);
                !mesh.contains(from) && mesh.first_crossing(from, self.end.to_shape(x)).is_some()
            }
            _ => false,
        }
    }

    /// Whether a point at `x` is inside (closer to the surface than `thickness`).
    pub fn is_inside(&self, x: DVec3, thickness: Real) -> bool {
        self.distance(x).0 - thickness < 0.0
    }

    /// The response of one point with friction `mu` and restitution `e` (the formulas above). Returns
    /// whether the point was inside.
    pub fn respond(&self, x: &mut DVec3, v: &mut DVec3, thickness: Real, mu: Real, e: Real, dt: Real) -> bool {
        self.respond_from(x, v, None, thickness, mu, e, dt)
    }

    /// [`Collider::respond`] for a point that was at `from` at the start of the step. When `from` was outside,
    /// the point leaves along the normal `n₀` there (the face, edge or corner it came through), to the first
    /// distance `thickness` along `n₀`: `x ← x + t n₀` with `t ← t + (thickness − φ(x + t n₀))` from
    /// `t = thickness − φ(x)` (monotone for convex shapes, since `∇φ·n₀ ≤ 1`). The nearest face of a deep
    /// point can be another one, which would move it around a corner and stretch the cloth there. Planes need
    /// no `from` (their normal is the same everywhere). A mesh takes `from` to find a face the point went
    /// through ([`super::TriangleMesh::first_crossing`]) and puts it back at `thickness` on the side it came from.
    #[allow(clippy::too_many_arguments)]
    pub fn respond_from(
        &self,
        x: &mut DVec3,
        v: &mut DVec3,
        from: Option<DVec3>,
        thickness: Real,
        mu: Real,
        e: Real,
        dt: Real,
    ) -> bool {
        // In the collider's frame: where the point is against where the shape is now, where it was against
        // where the shape was, and the velocity relative to the shape's.
        if !self.is_moving() {
            return self.respond_local(x, v, from, Coefficients { thickness, mu, e, dt });
        }
        let surface = self.surface_velocity(*x);
        let turn = self.end.rotation;
        let from = from.map(|f| self.start.to_shape(f));
        let mut local = self.end.to_shape(*x);
        let mut relative = turn.inverse() * (*v - surface);
        let touched = self.respond_local(&mut local, &mut relative, from, Coefficients { thickness, mu, e, dt });
        if touched {
            (*x, *v) = (self.end.to_world(local), turn * relative + surface);
        }
        touched
    }

    /// [`Collider::respond_from`] in the shape's own frame.
    fn respond_local(&self, x: &mut DVec3, v: &mut DVec3, from: Option<DVec3>, k: Coefficients) -> bool {
        let Coefficients { thickness, mu, e, dt } = k;
        if let (ColliderShape::Mesh(mesh), Some(from)) = (&self.shape, from) {
            // A mesh can be thin: a point that went through a face this step is put back on its side.
            if let Some((point, normal)) = mesh.first_crossing(from, *x).filter(|_| !mesh.contains(from)) {
                // At least a hair off the face, so the next step starts on its side (a point exactly on it
                // could not tell which side it came from).
                *x = point + thickness.max(SURFACE_GAP) * normal;
                respond_velocity(x, v, normal, mu, e, dt);
                self.keep_outside(x, thickness);
                return true;
            }
        }
        let (distance, mut n) = self.shape.distance(*x);
        let phi = distance - thickness;
        if phi >= 0.0 {
            return false;
        }
        let approach = match (&self.shape, from) {
            (ColliderShape::Plane { .. } | ColliderShape::Mesh(_), _) | (_, None) => None,
            (_, Some(from)) => {
                let (d0, n0) = self.shape.distance(from);
                (d0 >= thickness).then_some(n0)
            }
        };
        match approach {
            Some(n0) => {
                let mut t = -phi;
                for _ in 0..APPROACH_ITERATIONS {
                    let gap = thickness - self.shape.distance(*x + t * n0).0;
                    if gap <= 0.0 {
                        break;
                    }
                    t += gap;
                }
                *x += t * n0;
                n = n0;
            }
            None => *x -= phi * n,
        }
        respond_velocity(x, v, n, mu, e, dt);
        self.keep_outside(x, thickness);
        true
    }

    /// The slide that friction takes back runs in the tangent plane of the normal the point left along; on a
    /// curved shape, or where that normal is an approach normal across an edge, the plane cuts back into the
    /// shape. A point that ends inside is put back on the surface (at `thickness`) along the normal there.
    fn keep_outside(&self, x: &mut DVec3, thickness: Real) {
        let (distance, n) = self.shape.distance(*x);
        if distance < thickness {
            *x += (thickness - distance) * n;
        }
    }
}

/// What a response needs besides the point: its thickness, friction, restitution and the step.
#[derive(Clone, Copy)]
struct Coefficients {
    thickness: Real,
    mu: Real,
    e: Real,
    dt: Real,
}

/// The velocity response at a contact of normal `n` (the formulas of the module documentation): restitution
/// on the approaching normal velocity, Coulomb friction on the tangential one, and the slide friction
/// removed taken back from the position.
fn respond_velocity(x: &mut DVec3, v: &mut DVec3, n: DVec3, mu: Real, e: Real, dt: Real) {
    let vn = v.dot(n);
    if vn < 0.0 {
        let vt = *v - vn * n;
        let speed_t = vt.length();
        let keep = if speed_t > 0.0 { (1.0 - mu * (1.0 + e) * (-vn) / speed_t).max(0.0) } else { 0.0 };
        // The step moved the point by dt·v_t along the surface; friction takes back the part of that
        // slide it removes from the velocity, so a stuck point does not creep by g sin θ dt² per step.
        *x -= dt * (1.0 - keep) * vt;
        *v = vt * keep - e * vn * n;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ground(friction: Real, restitution: Real) -> Collider {
        Collider::plane("ground", DVec3::Y, 0.0, friction, restitution)
    }

    #[test]
    fn a_point_that_entered_a_box_through_its_top_leaves_through_the_top() {
        // Moved 0.3 down into a 1 m box (top at y = 0.5) near the edge x = 0.5: the nearest face is the side,
        // but it came from above.
        let shape = ColliderShape::Box {
            center: DVec3::ZERO,
            half_extents: DVec3::splat(0.5),
            rotation: glam::DQuat::IDENTITY,
        };
        let b = Collider::new("box", shape, 0.0, 0.0);
        let from = DVec3::new(0.45, 0.6, 0.0);
        let (mut x, mut v) = (DVec3::new(0.45, 0.2, 0.0), DVec3::new(0.0, -4.0, 0.0));
        assert!(b.respond_from(&mut x, &mut v, Some(from), 0.01, 0.0, 0.0, 0.1));
        assert!((x - DVec3::new(0.45, 0.51, 0.0)).length() < 1e-12, "{x}");
        assert_eq!(v, DVec3::ZERO);
        let (mut x, mut v) = (DVec3::new(0.45, 0.2, 0.0), DVec3::new(0.0, -4.0, 0.0));
        b.respond(&mut x, &mut v, 0.01, 0.0, 0.0, 0.1);
        assert!((x - DVec3::new(0.51, 0.2, 0.0)).length() < 1e-12, "without the start: the nearest face, {x}");
    }

    fn free(n: usize) -> ContactProperties {
        ContactProperties { pinned: vec![false; n], thickness: vec![0.0; n], friction: vec![None; n] }
    }

    #[test]
    fn a_point_inside_is_projected_and_bounces_with_restitution() {
        let mut s = State::new(vec![DVec3::new(0.0, -0.1, 0.0)], vec![DVec3::new(0.0, -2.0, 0.0)]);
        assert!(ground(0.0, 0.5).project(&mut s, None, &free(1), 0.0));
        assert_eq!(s.points.x[0], DVec3::ZERO);
        assert_eq!(s.points.v[0], DVec3::new(0.0, 1.0, 0.0));
    }

    #[test]
    fn friction_removes_at_most_mu_times_the_normal_impulse_and_sticks_below_it() {
        let mut s = State::new(vec![DVec3::new(0.0, -0.01, 0.0)], vec![DVec3::new(3.0, -1.0, 0.0)]);
        ground(0.5, 0.0).project(&mut s, None, &free(1), 0.0);
        assert!((s.points.v[0] - DVec3::new(2.5, 0.0, 0.0)).length() < 1e-15);
        let mut s = State::new(vec![DVec3::new(0.0, -0.01, 0.0)], vec![DVec3::new(0.3, -1.0, 0.0)]);
        ground(0.5, 0.0).project(&mut s, None, &free(1), 0.0);
        assert_eq!(s.points.v[0], DVec3::ZERO);
    }

    #[test]
    fn points_outside_and_pinned_points_are_left_alone() {
        let mut s = State::new(vec![DVec3::new(0.0, 0.1, 0.0), DVec3::new(0.0, -1.0, 0.0)], vec![DVec3::NEG_Y; 2]);
        let before = s.clone();
        let mut contact = free(2);
        contact.pinned[1] = true;
        assert!(!ground(0.5, 0.5).project(&mut s, None, &contact, 0.0));
        assert_eq!(s, before);
    }

    #[test]
    fn thickness_keeps_points_off_the_surface_and_own_friction_is_mixed() {
        let mut s = State::new(vec![DVec3::new(0.0, 0.001, 0.0)], vec![DVec3::new(1.0, -1.0, 0.0)]);
        let contact = ContactProperties { pinned: vec![false], thickness: vec![0.002], friction: vec![Some(0.25)] };
        assert!(ground(1.0, 0.0).project(&mut s, None, &contact, 0.0));
        assert_eq!(s.points.x[0].y, 0.002);
        // μ = sqrt(0.25 · 1.0) = 0.5: the tangential speed loses 0.5 · |v_n| = 0.5.
        assert!((s.points.v[0] - DVec3::new(0.5, 0.0, 0.0)).length() < 1e-15);
    }

    #[test]
    fn a_stuck_point_gives_back_the_slide_of_the_step() {
        // Slid 0.01 m during a step of 0.01 s at 1 m/s; friction stops it: the slide is undone.
        let mut s = State::new(vec![DVec3::new(0.01, -0.001, 0.0)], vec![DVec3::new(1.0, -5.0, 0.0)]);
        ground(1.0, 0.0).project(&mut s, None, &free(1), 0.01);
        assert!((s.points.x[0] - DVec3::ZERO).length() < 1e-15);
        assert_eq!(s.points.v[0], DVec3::ZERO);
    }

    /// Every point that comes in, from any side, at any angle and speed, leaves the response outside the shape
    /// (at its thickness), whatever the friction: the slide friction takes back runs along the tangent plane
    /// of the normal it left along, which on a curved shape or near an edge points back inside.
    #[test]
    fn no_point_is_left_inside_at_any_friction() {
        let mut rng = crate::particles::Rng::seeded(7, 0);
        let mut unit = || DVec3::new(rng.uniform(), rng.uniform(), rng.uniform()) * 2.0 - DVec3::ONE;
        let shapes = [
            ColliderShape::Sphere { center: DVec3::ZERO, radius: 0.4 },
            ColliderShape::Box {
                center: DVec3::ZERO,
                half_extents: DVec3::new(0.5, 0.3, 0.4),
                rotation: glam::DQuat::from_rotation_z(0.3),
            },
            ColliderShape::Capsule { a: DVec3::new(-0.3, 0.0, 0.0), b: DVec3::new(0.3, 0.1, 0.0), radius: 0.25 },
            ColliderShape::Mesh(crate::collide::triangle_mesh::tests::cube()),
        ];
        let samples: Vec<(DVec3, DVec3)> = (0..400).map(|_| (unit(), unit())).collect();
        for shape in shapes {
            for mu in [0.0, 0.5, 1.0] {
                let collider = Collider::new("c", shape.clone(), mu, 0.3);
                for (k, &(direction, jitter)) in samples.iter().enumerate() {
                    let thickness = if k % 2 == 0 { 0.0 } else { 0.01 };
                    // From 2 cm outside the surface along a random direction, moving inwards (and sideways).
                    let probe = shape.closest_point(0.5 * DVec3::ONE + direction);
                    let from = probe + (thickness + 0.02) * shape.distance(probe).1;
                    let dt = 1.0 / 60.0;
                    let mut v = (-shape.distance(from).1 * 2.0 + 1.5 * jitter) / 1.0;
                    let mut x = from + dt * v;
                    collider.respond_from(&mut x, &mut v, Some(from), thickness, mu, 0.3, dt);
                    let phi = shape.distance(x).0 - thickness;
                    assert!(phi > -1e-9, "{shape:?} μ = {mu}: from {from} left at φ = {phi:e} ({x})");
                }
            }
        }
    }
}

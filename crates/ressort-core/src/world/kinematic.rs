//! Kinematic rigid bodies: moved along keyframes by the World's *prescribed motion* phase, as colliders
//! and animated pins are. At a substep's start a body is put where its keyframes say, moving at the velocity
//! that takes it to its pose at the substep's end (what the contact solver sees: other bodies meet it as an
//! infinite mass moving so); at the end it is put on that pose exactly.
//!
//! Its shape frame at time `t` is `x(t) = x₀ + T(t)`, `q(t) = R(t) q₀` (`T`, `R` keyframed as a collider's
//! motion; `R = Rz(γ) Ry(β) Rx(α)` turns the body about its own origin).

use crate::collide::ColliderMotion;
use crate::math::{DQuat, DVec3, Real};
use crate::rigid::RigidBodies;
use crate::state::Bodies;

/// A body of the state that follows keyframes.
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicBody {
    /// Index among the rigid bodies (its motion must be [`crate::rigid::BodyMotion::Kinematic`]).
    pub body: usize,
    /// The shape frame's pose where the motion has not moved it.
    pub position: DVec3,
    pub orientation: DQuat,
    /// Translation and rotation (degrees) over time; its pivot is not used (the body turns about its own
    /// origin).
    pub motion: ColliderMotion,
}

impl KinematicBody {
    /// The shape frame's pose at `t`.
    pub fn pose(&self, t: Real) -> (DVec3, DQuat) {
        let pose = self.motion.pose(t);
        (self.position + pose.translation, (pose.rotation * self.orientation).normalize())
    }

    /// Puts the body at its pose at `start` and returns its velocity and angular velocity over the step to
    /// `end` (zero for a step of no length).
    pub fn place(&self, bodies: &RigidBodies, state: &mut Bodies, start: Real, end: Real) -> (DVec3, DVec3) {
        let principal = |t: Real| {
            let (position, orientation) = self.pose(t);
            bodies.bodies[self.body].state_pose(position, orientation)
        };
        let ((x0, q0), (x1, q1)) = (principal(start), principal(end));
        (state.x[self.body], state.q[self.body]) = (x0, q0);
        let h = end - start;
        if h <= 0.0 {
            return (DVec3::ZERO, DVec3::ZERO);
        }
        let turn = q1 * q0.inverse();
        let (axis, angle) = turn.to_axis_angle();
        let angle = if angle > std::f64::consts::PI { angle - 2.0 * std::f64::consts::PI } else { angle };
        ((x1 - x0) / h, axis * (angle / h))
    }

    /// Puts the body exactly on its pose at `t`.
    pub fn finish(&self, bodies: &RigidBodies, state: &mut Bodies, t: Real) {
        let (position, orientation) = self.pose(t);
        let (x, q) = bodies.bodies[self.body].state_pose(position, orientation);
        (state.x[self.body], state.q[self.body]) = (x, q);
    }
}

//! Joints between two rigid bodies, or a body and the world: ball, hinge, prismatic, fixed and distance
//! (rigid, a range, or a spring), hinges with limits and a motor, prismatics with limits, any of them
//! breakable above a force.
//!
//! Each joint is a few scalar rows of the constraint solver ([`super::solver`]), solved with the contacts in
//! the same sweeps. A row has a Jacobian `J` (an [`super::solver::Axis`]: a linear direction at two lever
//! arms, or an angular direction), taken at the substep's start where, as for contacts, an impulse acts at
//! one point on both sides (so joints conserve linear and angular momentum), and a position error `C`
//! measured at the poses of the free motion (`x_f, q_f`). The solver moves the bodies to
//! `x = x_f + h (v − v_f)` after it has solved the velocities, so to first order the error after the
//! substep is `C_f + h J (v − v_f)`; a row asks for
//!
//! ```text
//! equality      J v = J v_f − C_f / h                       the error gone at the substep's end
//! limit         J v ≥ J v_f − C_f / h,  λ ≥ 0               C ≥ 0 kept (speculative while C_f > 0)
//! motor         J v = ω_target,  |λ| ≤ h τ_max
//! spring        λ = −h (k (C₀ + C₁)/2 + c J v),  C₀ = C_f − h J v_f,  C₁ = C₀ + h J v
//!               the implicit midpoint rule on the spring (stable at any stiffness, and without the
//!               numerical damping of implicit Euler: a spring joint oscillates as long as its `c` lets it):
//!               J v + γ λ + k C₀/(h k/2 + c) = 0,  γ = 1/(h (h k/2 + c))    (the soft-constraint form of
//!               Catto, "Soft constraints", GDC 2011, there with implicit Euler's C₁)
//! ```
//! and, after the positions moved, the relax sweeps ask the equality rows for `J v = 0` and the limits that
//! touch for `J v ≥ 0` at the new poses (the velocity left by the correction is taken back, as for
//! contacts). Rows, by kind:
//!
//! ```text
//! point (ball, hinge, fixed)   3 rows along x, y, z:  C = p_b − p_a (the anchor as each body carries it)
//! align (hinge)                2 angular rows ⊥ the axis:  C = a_a × a_b (the axes as the bodies carry them)
//! lock (fixed, prismatic)      3 angular rows:  C = log(q_b (q_a q_rest)⁻¹), the rotation off the rest pose
//! slide (prismatic)            2 rows ⊥ the axis:  C = t·(p_b − p_a), the arm on `a` at `p_b`
//! hinge angle                  θ = atan2(a·(r_a × r_b), r_a·r_b), r the reference directions ⊥ the axis
//! distance                     C = |p_b − p_a| − L along the line of the anchors
//! ```
//! A joint whose linear impulse over a substep exceeds `h F_break` breaks at the end of that substep and
//! acts no more.

use crate::math::{DQuat, DVec3, Real};
use crate::state::Bodies;

use super::dynamics::RigidBodies;

/// What a joint leaves free.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// A shared point: three rotations free.
    Ball,
    /// A shared point and axis: one rotation free (a door, a wheel).
    Hinge,
    /// A shared orientation and a line: one translation free (a drawer, a piston).
    Prismatic,
    /// Welded: nothing free.
    Fixed,
    /// Anchors kept at a distance (a rod, a rope with `limits`, a spring with `spring`).
    Distance,
}

impl JointKind {
    pub const ALL: [JointKind; 5] = [Self::Ball, Self::Hinge, Self::Prismatic, Self::Fixed, Self::Distance];

    pub fn name(self) -> &'static str {
        match self {
            Self::Ball => "ball",
            Self::Hinge => "hinge",
            Self::Prismatic => "prismatic",
            Self::Fixed => "fixed",
            Self::Distance => "distance",
        }
    }
}

/// A hinge's motor: it drives the relative angular velocity about the axis to `velocity` with at most
/// `max_torque`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motor {
    /// [rad/s], of the second body relative to the first.
    pub velocity: Real,
    /// [N·m].
    pub max_torque: Real,
}

/// A distance joint's spring: the force `−k (|d| − L) − c d/dt |d|` along the line of the anchors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spring {
    /// `k` [N/m].
    pub stiffness: Real,
    /// `c` [N·s/m].
    pub damping: Real,
}

/// A joint as a scene declares it: the two sides, the anchors and axis in the world at the start.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSpec {
    pub kind: JointKind,
    /// The two sides: body indices, `None` for the world.
    pub bodies: [Option<usize>; 2],
    /// The anchor on each side, in the world at the start [m] (the same point but for a distance joint).
    pub anchors: [DVec3; 2],
    /// The hinge's or the prismatic's axis in the world at the start (any length but zero).
    pub axis: DVec3,
    /// The hinge's angle range [rad], the prismatic's travel [m] or the distance joint's length range [m].
    pub limits: Option<[Real; 2]>,
    pub motor: Option<Motor>,
    /// The distance joint's rest length [m]; the anchors' distance at the start when none.
    pub length: Option<Real>,
    pub spring: Option<Spring>,
    /// The force [N] above which the joint breaks.
    pub break_force: Option<Real>,
    /// Whether the two bodies still collide with each other (they do not by default: a joint usually holds
    /// two shapes that touch or overlap where they meet, as an elbow's bones do).
    pub collide: bool,
}

impl JointSpec {
    /// A joint of `kind` between `bodies` at one world `anchor`, with nothing else set.
    pub fn new(kind: JointKind, bodies: [Option<usize>; 2], anchor: DVec3) -> Self {
        Self {
            kind,
            bodies,
            anchors: [anchor; 2],
            axis: DVec3::Y,
            limits: None,
            motor: None,
            length: None,
            spring: None,
            break_force: None,
            collide: false,
        }
    }
}

/// Why a joint cannot be made.
#[derive(Clone, Debug, PartialEq)]
pub enum JointError {
    /// A side names no body of the world.
    NoSuchBody { side: usize, index: usize, bodies: usize },
    /// Both sides are the same body, or both the world.
    SameBody,
    /// The axis has no direction.
    ZeroAxis,
    /// A range whose lower end is above its upper one, or outside what the kind can measure.
    BadLimits { limits: [Real; 2], valid: &'static str },
}

impl std::fmt::Display for JointError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoSuchBody { side, index, bodies } => {
                write!(f, "side {side} names body {index}, but the world has {bodies} bodies")
            }
            Self::SameBody => write!(f, "a joint joins two different bodies, or a body and the world"),
            Self::ZeroAxis => write!(f, "the axis has length zero; give a direction"),
            Self::BadLimits { limits, valid } => {
                write!(f, "limits [{}, {}] are not valid: {valid}", limits[0], limits[1])
            }
        }
    }
}

impl std::error::Error for JointError {}

/// A joint, its anchors, axes and rest orientation carried by each side's principal frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub spec: JointSpec,
    /// The body of the second side (always a body), and of the first (`None`: the world).
    pub body: usize,
    pub other: Option<usize>,
    /// Anchor, axis and reference direction ⊥ the axis, in the frame of `other` (or the world), then of `body`.
    local_anchor: [DVec3; 2],
    local_axis: [DVec3; 2],
    local_reference: [DVec3; 2],
    /// `q_other⁻¹ q_body` at the start.
    rest: DQuat,
    /// Smallest and largest distance of a distance joint [m].
    range: [Real; 2],
}

/// The world pose of a side: a body's principal frame, or the world's.
fn side_pose(side: Option<usize>, state: &Bodies) -> (DVec3, DQuat) {
    side.map_or((DVec3::ZERO, DQuat::IDENTITY), |i| (state.x[i], state.q[i]))
}

/// A unit vector perpendicular to unit `n`, chosen the same way every time.
pub(super) fn perpendicular(n: DVec3) -> DVec3 {
    let axis = if n.x.abs() < 0.577 { DVec3::X } else { DVec3::Y };
    n.cross(axis).normalize()
}

impl Joint {
    /// The joint of `spec` on bodies at `state` (their start).
    pub fn new(spec: JointSpec, bodies: &RigidBodies, state: &Bodies) -> Result<Self, JointError> {
        for (side, index) in spec.bodies.iter().enumerate() {
            if let Some(&index) = index.as_ref().filter(|&&i| i >= bodies.len()) {
                return Err(JointError::NoSuchBody { side, index, bodies: bodies.len() });
            }
        }
        // The second side is always a body: a joint to the world names the world first.
        let (other, body, anchors) = match spec.bodies {
            [a, Some(b)] if a != Some(b) => (a, b, spec.anchors),
            [Some(a), None] => (None, a, [spec.anchors[1], spec.anchors[0]]),
            _ => return Err(JointError::SameBody),
        };
        let needs_axis = matches!(spec.kind, JointKind::Hinge | JointKind::Prismatic);
        let axis = spec.axis.normalize_or_zero();
        if needs_axis && axis == DVec3::ZERO {
            return Err(JointError::ZeroAxis);
        }
        let axis = if axis == DVec3::ZERO { DVec3::Y } else { axis };
        if let Some(limits) = spec.limits {
            let valid = match spec.kind {
                JointKind::Hinge => "a hinge's angles [rad] lie within [-π, π], the lower first",
                JointKind::Distance => "a distance range [m] is two lengths >= 0, the shorter first",
                _ => "a range is two numbers, the lower first",
            };
            let pi = std::f64::consts::PI;
            let bad = limits[0].partial_cmp(&limits[1]).is_none_or(|o| o.is_gt())
                || (spec.kind == JointKind::Hinge && (limits[0] < -pi || limits[1] > pi))
                || (spec.kind == JointKind::Distance && limits[0] < 0.0);
            if bad {
                return Err(JointError::BadLimits { limits, valid });
            }
        }
        let sides = [other, Some(body)];
        let reference = perpendicular(axis);
        let frame = |k: usize| side_pose(sides[k], state);
        let local = |k: usize, point: DVec3| {
            let (x, q) = frame(k);
            q.inverse() * (point - x)
        };
        let turn = |k: usize, direction: DVec3| frame(k).1.inverse() * direction;
        let length = spec.length.unwrap_or_else(|| (anchors[1] - anchors[0]).length());
        let range = match (spec.kind, spec.limits) {
            (JointKind::Distance, Some(limits)) => limits,
            _ => [length, length],
        };
        let rest = frame(0).1.inverse() * frame(1).1;
        Ok(Self {
            body,
            other,
            local_anchor: [local(0, anchors[0]), local(1, anchors[1])],
            local_axis: [turn(0, axis), turn(1, axis)],
            local_reference: [turn(0, reference), turn(1, reference)],
            rest,
            range,
            spec,
        })
    }

    /// Where the two sides carry the joint at `state`.
    pub(super) fn frames(&self, state: &Bodies) -> JointFrames {
        let sides = [self.other, Some(self.body)];
        let pose = |k: usize| side_pose(sides[k], state);
        let [(x_a, q_a), (x_b, q_b)] = [pose(0), pose(1)];
        JointFrames {
            centre: [x_a, x_b],
            anchor: [x_a + q_a * self.local_anchor[0], x_b + q_b * self.local_anchor[1]],
            axis: [q_a * self.local_axis[0], q_b * self.local_axis[1]],
            reference: [q_a * self.local_reference[0], q_b * self.local_reference[1]],
            orientation_error: rotation_vector(q_b * (q_a * self.rest).inverse()),
        }
    }

    /// The distance joint's length range [m].
    pub fn range(&self) -> [Real; 2] {
        self.range
    }
}

/// A joint as its sides carry it at one moment, in the world.
pub(super) struct JointFrames {
    /// The centres of mass of the first side (the origin for the world) and the second.
    pub centre: [DVec3; 2],
    pub anchor: [DVec3; 2],
    pub axis: [DVec3; 2],
    pub reference: [DVec3; 2],
    /// The rotation vector from the rest orientation of the second side to its orientation.
    pub orientation_error: DVec3,
}

impl JointFrames {
    /// The hinge angle of the second side about the first's axis, from the start [rad].
    pub fn angle(&self) -> Real {
        let [r_a, r_b] = self.reference;
        self.axis[0].dot(r_a.cross(r_b)).atan2(r_a.dot(r_b))
    }
}

/// The rotation vector `θ n` of unit quaternion `q` (the shorter way round).
pub fn rotation_vector(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-12 {
        return 2.0 * v;
    }
    (2.0 * s.atan2(q.w) / s) * v
}

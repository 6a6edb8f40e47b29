//! One rigid body: its shape, its mass and principal inertia, how it moves, its damping and contact
//! material.
//!
//! The state of a body is that of its principal frame: `x` the centre of mass, `q` the orientation of the
//! principal axes (`SEED.md` §1: `I_w = R I_body Rᵀ` with `I_body` diagonal). A scene places the shape's own
//! frame (the box's centre, the capsule's axis); [`RigidBody::frame`] holds the principal frame inside the
//! shape frame, and [`RigidBody::shape_pose`] turns a state back into the shape's pose.

use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::shape::SharedShape;

use super::shape::{BodyShape, ShapeError};
use crate::math::{DMat3, DQuat, DVec3, Real};
use crate::state::Bodies;

/// How a body moves.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BodyMotion {
    /// Moved by forces and contacts.
    #[default]
    Dynamic,
    /// Never moves; other bodies meet it as an infinite mass.
    Fixed,
    /// Moved along its keyframes by the World (not by forces); other bodies meet it as an infinite mass
    /// moving at its keyframes' velocity.
    Kinematic,
}

/// A rigid body's constants.
#[derive(Clone, Debug)]
pub struct RigidBody {
    pub shape: BodyShape,
    /// The parry shape of [`RigidBody::shape`] (contacts, bounding boxes).
    pub collision_shape: SharedShape,
    /// Mass [kg].
    pub mass: Real,
    /// Principal moments of inertia about the centre of mass [kg·m²].
    pub inertia: DVec3,
    /// The principal frame in the shape frame: the centre of mass, and the rotation of the principal axes.
    pub frame: (DVec3, DQuat),
    pub motion: BodyMotion,
    /// Multiplies the world's gravity on this body.
    pub gravity_scale: Real,
    /// `Ṗ = … − c P` [1/s].
    pub linear_damping: Real,
    /// `L̇ = … − c L` [1/s].
    pub angular_damping: Real,
    /// Coulomb coefficient μ ≥ 0.
    pub friction: Real,
    /// Restitution e ∈ [0, 1].
    pub restitution: Real,
}

/// Why a body cannot be built.
#[derive(Clone, Debug, PartialEq)]
pub enum RigidBodyError {
    Shape(ShapeError),
    /// A density or mass that is not finite and > 0.
    BadMass {
        what: &'static str,
        value: Real,
    },
}

impl std::fmt::Display for RigidBodyError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Shape(e) => e.fmt(f),
            Self::BadMass { what, value } => write!(f, "{what} = {value}: it must be finite and > 0"),
        }
    }
}

impl std::error::Error for RigidBodyError {}

impl From<ShapeError> for RigidBodyError {
    fn from(e: ShapeError) -> Self {
        Self::Shape(e)
    }
}

/// How a body's mass is given.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MassSpec {
    /// [kg/m³]
    Density(Real),
    /// [kg], spread uniformly over the shape.
    Mass(Real),
}

impl RigidBody {
    /// A dynamic body of `shape` with its mass properties from `mass` (parry's for a uniform density), no
    /// damping, full gravity, friction 0.5 and restitution 0.
    pub fn new(shape: BodyShape, mass: MassSpec) -> Result<Self, RigidBodyError> {
        let collision_shape = shape.to_parry()?;
        let unit = collision_shape.mass_properties(1.0);
        let density = match mass {
            MassSpec::Density(d) if d.is_finite() && d > 0.0 => d,
            MassSpec::Mass(m) if m.is_finite() && m > 0.0 => m / unit.mass(),
            MassSpec::Density(value) => return Err(RigidBodyError::BadMass { what: "density", value }),
            MassSpec::Mass(value) => return Err(RigidBodyError::BadMass { what: "mass", value }),
        };
        let properties: MassProperties = collision_shape.mass_properties(density);
        Ok(Self {
            shape,
            collision_shape,
            mass: properties.mass(),
            inertia: properties.principal_inertia(),
            frame: (properties.local_com, properties.principal_inertia_local_frame),
            motion: BodyMotion::Dynamic,
            gravity_scale: 1.0,
            linear_damping: 0.0,
            angular_damping: 0.0,
            friction: 0.5,
            restitution: 0.0,
        })
    }

    /// Whether forces and contacts move the body.
    pub fn is_dynamic(&self) -> bool {
        self.motion == BodyMotion::Dynamic
    }

    /// `1/M`, 0 for a body that does not move.
    pub fn inverse_mass(&self) -> Real {
        if self.is_dynamic() {
            1.0 / self.mass
        } else {
            0.0
        }
    }

    /// The matrix `I_w⁻¹ = R I_body⁻¹ Rᵀ` at orientation `q`; 0 for a body that does not move.
    pub fn world_inverse_inertia(&self, q: DQuat) -> DMat3 {
        if self.is_dynamic() {
            let rotation = DMat3::from_quat(q);
            rotation * DMat3::from_diagonal(self.inertia.recip()) * rotation.transpose()
        } else {
            DMat3::ZERO
        }
    }

    /// `I_w⁻¹ a = R I_body⁻¹ Rᵀ a` at orientation `q`; 0 for a body that does not move.
    pub fn inverse_inertia_times(&self, q: DQuat, a: DVec3) -> DVec3 {
        if self.is_dynamic() {
            q * ((q.inverse() * a) / self.inertia)
        } else {
            DVec3::ZERO
        }
    }

    /// `ω = I_w⁻¹ L` [rad/s].
    pub fn angular_velocity(&self, q: DQuat, l: DVec3) -> DVec3 {
        self.inverse_inertia_times(q, l)
    }

    /// The principal frame's state `(x, q)` for the shape frame at `position`, `orientation`.
    pub fn state_pose(&self, position: DVec3, orientation: DQuat) -> (DVec3, DQuat) {
        let (com, axes) = self.frame;
        (position + orientation * com, (orientation * axes).normalize())
    }

    /// The shape frame's pose for the state `(x, q)`.
    pub fn shape_pose(&self, x: DVec3, q: DQuat) -> (DVec3, DQuat) {
        let (com, axes) = self.frame;
        let orientation = q * axes.inverse();
        (x - orientation * com, orientation)
    }

    /// Appends to `state` the body with its shape frame at `position`, `orientation`, moving at `velocity`
    /// (of its centre of mass) and `angular_velocity` (world frame); a body that is not dynamic has no
    /// momenta (its motion, if any, is its keyframes').
    pub fn push_state(
        &self,
        state: &mut Bodies,
        (position, orientation): (DVec3, DQuat),
        velocity: DVec3,
        angular_velocity: DVec3,
    ) {
        let (x, q) = self.state_pose(position, orientation);
        let (p, l) =
            if self.is_dynamic() { self.momenta(q, velocity, angular_velocity) } else { (DVec3::ZERO, DVec3::ZERO) };
        state.x.push(x);
        state.q.push(q);
        state.p.push(p);
        state.l.push(l);
    }

    /// The momenta `(P, L)` of the velocity `v` of the centre of mass and the angular velocity `ω` (world
    /// frame) at orientation `q`.
    pub fn momenta(&self, q: DQuat, v: DVec3, omega: DVec3) -> (DVec3, DVec3) {
        (self.mass * v, q * (self.inertia * (q.inverse() * omega)))
    }
}

//! The free motion of rigid bodies, `SEED.md` §1, the rate every integrator of the menu steps:
//!
//! ```text
//! ẋ = v = P / M          q̇ = ½ (0, ω) ⊗ q,  ω = I_w⁻¹ L = R I_body⁻¹ Rᵀ L
//! Ṗ = M s g − c P         L̇ = − c_ω L
//! ```
//! (`s` the body's gravity scale, `c`, `c_ω` its damping rates). Forces between bodies — contacts and
//! joints — are impulses of the World's constraints phase, not part of this rate: between contacts each body
//! moves on its own, which lets the two implicit schemes treat each body alone:
//!
//! * symplectic Euler kicks `P` and `L`, then drifts `x` with the new `v` and turns `q` by the implicit
//!   midpoint rotation of [`super::rotation`] (energy and |L| of a free body conserved exactly);
//! * implicit Euler solves the backward step in closed form for `P` and `L` (the damping implicit) and by the
//!   backward rotation of [`super::rotation`] for `q`.
//!
//! Fixed bodies have zero rates. The energy is `P²/2M + ½ L·ω − M s g·x`.

use super::body::RigidBody;
use super::rotation::{cayley, solve_rotation, RotationRule};
use crate::math::{DQuat, DVec3, Real};
use crate::state::{normalize_orientations, Bodies, BodyRates, State};
use crate::system::Energy;

/// Every body of a system, and the gravity they fall under.
#[derive(Clone, Debug, Default)]
pub struct RigidBodies {
    pub bodies: Vec<RigidBody>,
    /// The world's uniform acceleration [m/s²] (each body scales it by its gravity scale).
    pub gravity: DVec3,
}

impl RigidBodies {
    pub fn new(bodies: Vec<RigidBody>) -> Self {
        Self { bodies, gravity: DVec3::ZERO }
    }

    pub fn len(&self) -> usize {
        self.bodies.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// `M s g` of body `i` [N].
    fn weight(&self, body: &RigidBody) -> DVec3 {
        body.mass * body.gravity_scale * self.gravity
    }

    /// `(ẋ, q̇, Ṗ, L̇)` of every body.
    pub fn eval(&self, state: &Bodies, rate: &mut BodyRates) {
        for (i, body) in self.bodies.iter().enumerate() {
            let (q, p, l) = (state.q[i], state.p[i], state.l[i]);
            if !body.is_dynamic() {
                rate.dx[i] = DVec3::ZERO;
                rate.dq[i] = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
                rate.dp[i] = DVec3::ZERO;
                rate.dl[i] = DVec3::ZERO;
                continue;
            }
            let omega = body.angular_velocity(q, l);
            rate.dx[i] = p / body.mass;
            rate.dq[i] = (DQuat::from_xyzw(omega.x, omega.y, omega.z, 0.0) * q) * 0.5;
            rate.dp[i] = self.weight(body) - body.linear_damping * p;
            rate.dl[i] = -body.angular_damping * l;
        }
    }

    /// Symplectic Euler's position rate at the kicked momenta: `ẋ = P/M` and the `q̇` that takes `q` to
    /// `q ⊗ C(hω)` over the step `h`, `ω` the implicit midpoint rotation's.
    pub fn position_rate(&self, state: &Bodies, h: Real, rate: &mut BodyRates) {
        for (i, body) in self.bodies.iter().enumerate() {
            if !body.is_dynamic() {
                rate.dx[i] = DVec3::ZERO;
                rate.dq[i] = DQuat::from_xyzw(0.0, 0.0, 0.0, 0.0);
                continue;
            }
            let q = state.q[i];
            rate.dx[i] = state.p[i] / body.mass;
            let turned =
                q * cayley(h * solve_rotation(body.inertia, q.inverse() * state.l[i], h, RotationRule::Midpoint));
            rate.dq[i] = (turned - q) * (1.0 / h);
        }
    }

    /// One backward Euler step of `h` for every body: `P₁ = (P₀ + h M s g)/(1 + h c)`, `x₁ = x₀ + h P₁/M`,
    /// `L₁ = L₀/(1 + h c_ω)`, `q₁ = q₀ ⊗ C(hω)` with `ω` the backward rotation's.
    /// The clock does not move.
    pub fn implicit_step(&self, state: &mut State, h: Real) {
        let state = &mut state.bodies;
        for (i, body) in self.bodies.iter().enumerate() {
            if !body.is_dynamic() {
                continue;
            }
            let p = (state.p[i] + h * self.weight(body)) / (1.0 + h * body.linear_damping);
            let l = state.l[i] / (1.0 + h * body.angular_damping);
            let q = state.q[i];
            let omega = solve_rotation(body.inertia, q.inverse() * l, h, RotationRule::Backward);
            state.x[i] += h * p / body.mass;
            state.q[i] = q * cayley(h * omega);
            state.p[i] = p;
            state.l[i] = l;
        }
        normalize_orientations(&mut state.q);
    }

    /// Kinetic energy `P²/2M + ½ L·ω` and the potential of gravity `−M s g·x` [J].
    pub fn energy(&self, state: &Bodies) -> Energy {
        let mut e = Energy::default();
        for (i, body) in self.bodies.iter().enumerate().filter(|(_, b)| b.is_dynamic()) {
            let omega = body.angular_velocity(state.q[i], state.l[i]);
            e.kinetic += 0.5 * state.p[i].length_squared() / body.mass + 0.5 * state.l[i].dot(omega);
            e.potential -= self.weight(body).dot(state.x[i]);
        }
        e
    }

    /// Velocity of body `i`'s centre of mass [m/s].
    pub fn velocity(&self, state: &Bodies, i: usize) -> DVec3 {
        state.p[i] * self.bodies[i].inverse_mass()
    }

    /// Angular velocity of body `i` [rad/s].
    pub fn angular_velocity(&self, state: &Bodies, i: usize) -> DVec3 {
        self.bodies[i].angular_velocity(state.q[i], state.l[i])
    }

    /// The velocity and angular velocity of every body: a dynamic body's from its momenta, another's from
    /// `moving` (a kinematic body's, from its keyframes; zero for a fixed one, or when `moving` is empty).
    pub fn velocities(&self, state: &Bodies, moving: &[(DVec3, DVec3)]) -> Vec<(DVec3, DVec3)> {
        (0..self.len()).map(|i| self.velocity_of(state, moving, i)).collect()
    }

    /// Body `i`'s entry of [`RigidBodies::velocities`].
    pub fn velocity_of(&self, state: &Bodies, moving: &[(DVec3, DVec3)], i: usize) -> (DVec3, DVec3) {
        if self.bodies[i].is_dynamic() {
            (self.velocity(state, i), self.angular_velocity(state, i))
        } else {
            moving.get(i).copied().unwrap_or((DVec3::ZERO, DVec3::ZERO))
        }
    }

    /// Total mass of the dynamic bodies [kg].
    pub fn dynamic_mass(&self) -> Real {
        self.bodies.iter().filter(|b| b.is_dynamic()).map(|b| b.mass).sum()
    }
}

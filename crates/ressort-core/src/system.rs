//! What every integrator consumes: a system in first-order form `u' = F(t, u)`, with optional richer
//! forms (mechanical, linear) that implicit Euler uses when a system offers them.

use crate::linear_system::LinearSystem;
use crate::math::{DVec3, Real};
use crate::mechanical_system::MechanicalSystem;
use crate::particles::ParticleDynamics;
use crate::state::{State, StateDot};

/// Energy of a state, split so a report can show where it went [J].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energy {
    /// `Σ ½ mᵢ |vᵢ|²`.
    pub kinetic: Real,
    /// Sum of every conservative model's potential (springs, gravity).
    pub potential: Real,
}

impl Energy {
    /// Kinetic plus potential.
    pub fn total(&self) -> Real {
        self.kinetic + self.potential
    }
}

/// A system of ordinary differential equations on a [`State`].
///
/// The Runge–Kutta family needs only [`System::eval`]. Symplectic Euler also asks for
/// [`System::position_rate`] at the updated velocities. Implicit Euler uses the mechanical form
/// (`M ẍ = f(x, v)` with force Jacobians) or the linear form (`U' = A U + b`), whichever is offered.
pub trait System: Send + Sync {
    /// Number of point masses in the state.
    fn particle_count(&self) -> usize;

    /// `rate ← F(t, u)`: position rates and accelerations. `rate` already holds `particle_count()` entries.
    fn eval(&self, state: &State, rate: &mut StateDot);

    /// `dx ← ∂x/∂t` at `state`; for a mechanical system simply the velocities.
    fn position_rate(&self, state: &State, dx: &mut [DVec3]) {
        dx.copy_from_slice(&state.particle_v);
    }

    /// The mechanical form, when the system is `M ẍ = f(x, v, t)`.
    fn as_mechanical(&self) -> Option<&MechanicalSystem> {
        None
    }

    /// The linear form, when the system is `U' = A U + b`.
    fn as_linear(&self) -> Option<&LinearSystem> {
        None
    }

    /// Kinetic and potential energy, when the system defines them.
    fn energy(&self, _state: &State) -> Option<Energy> {
        None
    }

    /// Mass of each point [kg], when the system has masses (for energy bounds and advice).
    fn particle_mass(&self) -> Option<&[Real]> {
        None
    }

    /// The particle-system form, when the points are independent under force fields (implicit Euler
    /// solves each point on its own).
    fn as_particles(&self) -> Option<&ParticleDynamics> {
        None
    }

    /// The same, for births and deaths between steps.
    fn as_particles_mut(&mut self) -> Option<&mut ParticleDynamics> {
        None
    }
}

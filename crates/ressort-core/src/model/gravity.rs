//! Uniform gravity: `fᵢ = mᵢ g`, potential `E = −Σ mᵢ g·xᵢ`.

use crate::force_model::{ForceContext, ForceJacobian, ForceModel};
use crate::math::{DVec3, Real};
use crate::state::State;

/// Uniform gravitational acceleration `g` [m/s²] on every point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    pub acceleration: DVec3,
}

impl ForceModel for Gravity {
    fn name(&self) -> &'static str {
        "gravity"
    }

    fn add_forces(&self, ctx: &ForceContext, _state: &State, f: &mut [DVec3]) {
        for (fi, m) in f.iter_mut().zip(ctx.particle_mass) {
            *fi += *m * self.acceleration;
        }
    }

    fn uniform_acceleration(&self) -> Option<DVec3> {
        Some(self.acceleration)
    }

    /// A constant force: both Jacobians are zero.
    fn add_jacobian(&self, _ctx: &ForceContext, _state: &State, _jac: &mut ForceJacobian) {}

    fn potential_energy(&self, ctx: &ForceContext, state: &State) -> Real {
        -ctx.particle_mass.iter().zip(&state.points.x).map(|(m, x)| m * self.acceleration.dot(*x)).sum::<Real>()
    }
}

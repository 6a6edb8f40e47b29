//! Linear (Stokes-like) air drag relative to a wind velocity: `fᵢ = −c mᵢ (vᵢ − w)`.
//!
//! The coefficient `c` [1/s] is an acceleration per unit relative speed, so every point slows at the same
//! rate whatever its mass (a free point's relative velocity decays as `e^{−c t}`). `D = −∂f/∂v = c mᵢ I`.

use crate::force_model::{ForceContext, ForceJacobian, ForceModel};
use crate::math::{DMat3, DVec3, Real};
use crate::state::State;

/// Linear drag towards the wind velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearDrag {
    /// `c` [1/s].
    pub coefficient: Real,
    /// Wind velocity `w` [m/s].
    pub wind: DVec3,
}

impl ForceModel for LinearDrag {
    fn name(&self) -> &'static str {
        "drag"
    }

    fn add_forces(&self, ctx: &ForceContext, state: &State, f: &mut [DVec3]) {
        for ((fi, m), v) in f.iter_mut().zip(ctx.particle_mass).zip(&state.particle_v) {
            *fi -= self.coefficient * *m * (*v - self.wind);
        }
    }

    fn add_jacobian(&self, ctx: &ForceContext, _state: &State, jac: &mut ForceJacobian) {
        let pattern = jac.damping.pattern().clone();
        for (i, m) in ctx.particle_mass.iter().enumerate() {
            jac.damping.add_at(pattern.diagonal_slot(i), DMat3::from_diagonal(DVec3::splat(self.coefficient * m)));
        }
    }

    fn potential_energy(&self, _ctx: &ForceContext, _state: &State) -> Real {
        0.0
    }
}

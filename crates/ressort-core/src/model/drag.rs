//! Linear (Stokes-like) air drag relative to a wind velocity: `fᵢ = −c mᵢ (vᵢ − w)`.
//!
//! The coefficient `c` [1/s] is an acceleration per unit relative speed, so every point slows at the same
//! rate whatever its mass (a free point's relative velocity decays as `e^{−c t}`). `D = −∂f/∂v = c mᵢ I`.

use crate::force_model::{ForceContext, ForceJacobian, ForceModel};
use crate::math::{DMat3, DVec3, Real};
use crate::state::State;

/// Linear drag towards the wind velocity.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearDrag {
    /// `c` [1/s].
    pub coefficient: Real,
    /// Wind velocity `w` [m/s].
    pub wind: DVec3,
    /// The points it acts on (`None`: all).
    pub particles: Option<std::ops::Range<usize>>,
}

impl LinearDrag {
    /// Drag on every point.
    pub fn everywhere(coefficient: Real, wind: DVec3) -> Self {
        Self { coefficient, wind, particles: None }
    }

    fn range(&self, n: usize) -> std::ops::Range<usize> {
        self.particles.clone().map_or(0..n, |r| r.start.min(n)..r.end.min(n))
    }
}

impl ForceModel for LinearDrag {
    fn name(&self) -> &'static str {
        "drag"
    }

    fn add_forces(&self, ctx: &ForceContext, state: &State, f: &mut [DVec3]) {
        for i in self.range(f.len()) {
            f[i] -= self.coefficient * ctx.particle_mass[i] * (state.particle_v[i] - self.wind);
        }
    }

    fn add_jacobian(&self, ctx: &ForceContext, _state: &State, jac: &mut ForceJacobian) {
        let pattern = jac.damping.pattern().clone();
        for i in self.range(ctx.particle_mass.len()) {
            let block = DMat3::from_diagonal(DVec3::splat(self.coefficient * ctx.particle_mass[i]));
            jac.damping.add_at(pattern.diagonal_slot(i), block);
        }
    }

    fn potential_energy(&self, _ctx: &ForceContext, _state: &State) -> Real {
        0.0
    }
}

//! Linear (Stokes-like) air drag relative to a wind velocity: `fᵢ = −c mᵢ (vᵢ − w(xᵢ, t))`.
//!
//! The coefficient `c` [1/s] is an acceleration per unit relative speed, so every point slows at the same
//! rate whatever its mass (a free point's relative velocity decays as `e^{−c t}`). `D = −∂f/∂v = c mᵢ I`.
//! A turbulent wind adds seeded curl noise carried along by its wind: `w = w₀ + Σₖ τₖ uₖ(x − wₖ t, t)`
//! (see [`CurlNoise`]); then `K = −∂f/∂x = −c mᵢ Σₖ τₖ ∇uₖ` (not symmetric, so the solver-safe
//! [`JacobianMode::Definite`] form leaves it out: the turbulence is explicit in position).

use crate::force_model::{ForceContext, ForceJacobian, ForceModel, JacobianMode};
use crate::math::{DMat3, DVec3, Real};
use crate::particles::CurlNoise;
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
    /// Turbulent parts of the wind.
    pub turbulence: Vec<Turbulence>,
}

/// Seeded turbulence of intensity `intensity` [m/s], carried along at `carried_by` [m/s].
#[derive(Clone, Debug, PartialEq)]
pub struct Turbulence {
    pub intensity: Real,
    pub carried_by: DVec3,
    pub noise: CurlNoise,
}

impl Turbulence {
    /// Its part of the wind at `x` and time `t`: `τ u(x − w t, t)`.
    pub fn velocity(&self, x: DVec3, t: Real) -> DVec3 {
        self.intensity * self.noise.velocity(x - self.carried_by * t, t)
    }

    /// `∂/∂x` of [`Turbulence::velocity`]: `τ ∇u(x − w t, t)`.
    pub fn gradient(&self, x: DVec3, t: Real) -> DMat3 {
        self.intensity * self.noise.gradient(x - self.carried_by * t, t)
    }
}

impl LinearDrag {
    /// The wind at `x` and time `t`.
    pub fn wind_at(&self, x: DVec3, t: Real) -> DVec3 {
        self.turbulence.iter().fold(self.wind, |w, k| w + k.velocity(x, t))
    }
}

impl LinearDrag {
    /// Drag on every point.
    pub fn everywhere(coefficient: Real, wind: DVec3) -> Self {
        Self { coefficient, wind, particles: None, turbulence: Vec::new() }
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
        let t = state.time;
        for i in self.range(f.len()) {
            let w = if self.turbulence.is_empty() { self.wind } else { self.wind_at(state.points.x[i], t) };
            f[i] -= self.coefficient * ctx.particle_mass[i] * (state.points.v[i] - w);
        }
    }

    fn add_jacobian(&self, ctx: &ForceContext, state: &State, jac: &mut ForceJacobian) {
        let pattern = jac.damping.pattern().clone();
        let exact = jac.mode == JacobianMode::Exact && !self.turbulence.is_empty();
        for i in self.range(ctx.particle_mass.len()) {
            let cm = self.coefficient * ctx.particle_mass[i];
            jac.damping.add_at(pattern.diagonal_slot(i), DMat3::from_diagonal(DVec3::splat(cm)));
            if exact {
                let (x, t) = (state.points.x[i], state.time);
                let grad = self.turbulence.iter().fold(DMat3::ZERO, |g, k| g + k.gradient(x, t));
                jac.stiffness.add_at(pattern.diagonal_slot(i), -cm * grad);
            }
        }
    }

    fn potential_energy(&self, _ctx: &ForceContext, _state: &State) -> Real {
        0.0
    }

    /// `ψ = Σ ½ c m |v − w|²` (the wind `w` taken where each point is).
    fn dissipation(&self, ctx: &ForceContext, state: &State) -> Real {
        let t = state.time;
        self.range(ctx.particle_mass.len())
            .map(|i| {
                let w = if self.turbulence.is_empty() { self.wind } else { self.wind_at(state.points.x[i], t) };
                0.5 * self.coefficient * ctx.particle_mass[i] * (state.points.v[i] - w).length_squared()
            })
            .sum()
    }
}

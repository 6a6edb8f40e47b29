//! Classic fourth-order Runge–Kutta:
//! `k₁ = F(u)`, `k₂ = F(u + Δt/2 k₁)`, `k₃ = F(u + Δt/2 k₂)`, `k₄ = F(u + Δt k₃)`,
//! `u ← u + Δt/6 (k₁ + 2k₂ + 2k₃ + k₄)`.

use super::{Integrator, StepReport};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{State, StateDot};
use crate::system::System;

/// RK4.
#[derive(Default)]
pub struct Rk4 {
    k: [StateDot; 4],
    stage: State,
}

impl Integrator for Rk4 {
    fn name(&self) -> &'static str {
        "rk4"
    }

    fn order(&self) -> u32 {
        4
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        let [k1, k2, k3, k4] = &mut self.k;
        for k in [&mut *k1, &mut *k2, &mut *k3, &mut *k4] {
            k.reset(state);
        }
        system.eval(state, k1);
        self.stage.advance_from(state, 0.5 * dt, k1);
        system.eval(&self.stage, k2);
        self.stage.advance_from(state, 0.5 * dt, k2);
        system.eval(&self.stage, k3);
        self.stage.advance_from(state, dt, k3);
        system.eval(&self.stage, k4);
        let sixth = 1.0 / 6.0;
        self.stage.stage(state, dt, 1.0, &[sixth, 2.0 * sixth, 2.0 * sixth, sixth], &self.k);
        std::mem::swap(state, &mut self.stage);
        Ok(StepReport { steps_accepted: 1, function_evaluations: 4, last_dt: dt, ..Default::default() })
    }

    fn reset(&mut self) {}
}

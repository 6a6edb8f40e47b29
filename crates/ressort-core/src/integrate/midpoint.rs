//! Explicit midpoint rule (RK2), lecture §2:
//! `u^{k+½} = u^k + Δt/2 F(u^k)`, `u^{k+1} = u^k + Δt F(u^{k+½})`.
//!
//! Second order; exact on free fall (`x_k = x₀ + kΔt v₀ + (kΔt)²/2 g`), since the velocity is linear in t.

use super::{Integrator, StepReport};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{State, StateDot};
use crate::system::System;

/// RK2, midpoint variant.
#[derive(Default)]
pub struct Midpoint {
    k1: StateDot,
    k2: StateDot,
    half: State,
}

impl Integrator for Midpoint {
    fn name(&self) -> &'static str {
        "midpoint"
    }

    fn order(&self) -> u32 {
        2
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        self.k1.reset(state);
        self.k2.reset(state);
        system.eval(state, &mut self.k1);
        self.half.advance_from(state, 0.5 * dt, &self.k1);
        system.eval(&self.half, &mut self.k2);
        state.advance(dt, &self.k2);
        Ok(StepReport { steps_accepted: 1, function_evaluations: 2, last_dt: dt, ..Default::default() })
    }

    fn reset(&mut self) {}
}

//! Explicit (forward) Euler: `u^{k+1} = u^k + Δt F(t_k, u^k)` (lecture §2).
//!
//! On free fall it gives `x_k = x₀ + kΔt v₀ + k(k−1)/2 Δt² g`: first order, above the parabola.
//! On an undamped spring its amplification factor `|1 + iωΔt| > 1`: it always diverges.

use super::{Integrator, StepReport};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{State, StateDot};
use crate::system::System;

/// Forward Euler.
#[derive(Default)]
pub struct ExplicitEuler {
    rate: StateDot,
}

impl Integrator for ExplicitEuler {
    fn name(&self) -> &'static str {
        "explicit_euler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        self.rate.reset(state);
        system.eval(state, &mut self.rate);
        state.advance(dt, &self.rate);
        Ok(StepReport { steps_accepted: 1, function_evaluations: 1, last_dt: dt, ..Default::default() })
    }

    fn reset(&mut self) {}
}

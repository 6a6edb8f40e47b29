//! Symplectic (semi-implicit) Euler, the lecture's cloth loop: `v ← v + Δt F(x, v)/m`, then `x ← x + Δt v`
//! with the new velocity.
//!
//! It is first order but preserves a modified energy: on an undamped spring of frequency ω the energy
//! error stays bounded (of relative size ~ωΔt/2) for all time, stable while `ωΔt < 2`.

use super::{Integrator, StepReport};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{State, StateDot};
use crate::system::System;

/// Semi-implicit Euler: velocities first, then positions from the new velocities.
#[derive(Default)]
pub struct SymplecticEuler {
    rate: StateDot,
}

impl Integrator for SymplecticEuler {
    fn name(&self) -> &'static str {
        "symplectic_euler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        self.rate.reset(state);
        system.eval(state, &mut self.rate);
        state.kick(dt, &self.rate);
        system.position_rate(state, dt, &mut self.rate);
        state.drift(dt, &self.rate);
        state.time += dt;
        Ok(StepReport { steps_accepted: 1, function_evaluations: 1, last_dt: dt, ..Default::default() })
    }

    fn reset(&mut self) {}

    fn is_kick_drift(&self) -> bool {
        true
    }
}

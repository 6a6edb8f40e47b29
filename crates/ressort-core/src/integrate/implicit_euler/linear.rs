//! Implicit Euler on the linear form `U' = A U + b`, solved exactly:
//! `U^{k+1} = (I − Δt A)⁻¹ (U^k + Δt b)`. On free fall it gives `x_k = x₀ + kΔt v₀ + k(k+1)/2 Δt² g`: first
//! order, below the parabola. Cost: one dense LU factorisation per step size, one solve per step.

use crate::dense::{DenseLu, DenseMatrix};
use crate::error::StepError;
use crate::math::Real;
use crate::state::State;
use crate::system::Linear;

use super::super::{same_step, StepReport};

/// The factor of `I − Δt A` for the step it was computed for.
#[derive(Default)]
pub struct LinearStep {
    factored: Option<(Real, DenseLu)>,
}

impl LinearStep {
    pub fn step(&mut self, system: &dyn Linear, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        let a = system.matrix();
        if self.factored.as_ref().is_none_or(|(h, _)| !same_step(*h, dt)) {
            let mut m = DenseMatrix::zeros(a.size);
            for r in 0..a.size {
                for c in 0..a.size {
                    m.data[r * a.size + c] = Real::from(u8::from(r == c)) - dt * a.get(r, c);
                }
            }
            let lu = DenseLu::factor(&m).map_err(|_| StepError::SingularSystem { time: state.time, dt })?;
            self.factored = Some((dt, lu));
        }
        let (h, lu) = self.factored.as_ref().expect("factored above");
        let rhs: Vec<Real> = state.to_flat().iter().zip(system.offset()).map(|(u, b)| u + h * b).collect();
        state.set_from_flat(&lu.solve(&rhs));
        state.time += dt;
        Ok(StepReport { steps_accepted: 1, function_evaluations: 1, last_dt: dt, ..Default::default() })
    }
}

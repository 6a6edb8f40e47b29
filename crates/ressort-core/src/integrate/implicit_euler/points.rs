//! Implicit Euler on independent points (particle systems): each point's backward Euler equations
//! `v₁ = v₀ + Δt a(x₀ + Δt v₁, v₁, t + Δt)`, `x₁ = x₀ + Δt v₁` solved by Newton's method on `v₁` with the
//! 3×3 matrix `I − Δt ∂a/∂v − Δt² ∂a/∂x`, from `v₁ = v₀`; one iteration is exact for fields linear in `x`
//! and `v` (gravity, drag). Cost: a few field evaluations per point.

use crate::error::StepError;
use crate::math::{DMat3, Real};
use crate::state::State;
use crate::system::IndependentPoints;

use super::super::StepReport;

/// Newton iterations per point before a step is declared unsolvable.
const NEWTON_ITERATIONS: usize = 20;

/// One backward Euler step of every point.
pub fn step_points(dynamics: &dyn IndependentPoints, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
    let t1 = state.time + dt;
    let time = state.time;
    let mut evaluations: u64 = 0;
    let (positions, velocities) = state.dofs_mut();
    for (x, v) in positions.iter_mut().zip(velocities.iter_mut()) {
        let (x0, v0) = (*x, *v);
        let mut v1 = v0;
        let mut converged = false;
        for _ in 0..NEWTON_ITERATIONS {
            evaluations += 1;
            let residual = v1 - v0 - dt * dynamics.acceleration(x0 + dt * v1, v1, t1);
            if residual.length() <= 1e-13 * (1.0 + v1.length()) {
                converged = true;
                break;
            }
            let (ax, av) = dynamics.jacobian(x0 + dt * v1, v1, t1);
            let matrix = DMat3::IDENTITY - dt * av - (dt * dt) * ax;
            if matrix.determinant().abs() < 1e-300 {
                return Err(StepError::SingularSystem { time, dt });
            }
            v1 -= matrix.inverse() * residual;
        }
        if !converged {
            return Err(StepError::SingularSystem { time, dt });
        }
        *v = v1;
        *x = x0 + dt * v1;
    }
    state.time = t1;
    Ok(StepReport { steps_accepted: 1, function_evaluations: evaluations, last_dt: dt, ..Default::default() })
}

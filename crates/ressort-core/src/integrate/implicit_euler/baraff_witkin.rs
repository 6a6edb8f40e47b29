//! The linearised step of Baraff & Witkin (1998, eq. 16). With `K = −∂f/∂x` and `D = −∂f/∂v`, linearising
//! `f(x + Δx, v + Δv)` with `Δx = Δt (v + Δv)` gives
//!
//! ```text
//! (M + Δt D + Δt² K) Δv = Δt (f − Δt K v),      v ← v + Δv,   x ← x + Δt v
//! ```
//!
//! which is the lecture's `(I − Δt M⁻¹ ∂f/∂v − Δt² M⁻¹ ∂f/∂x) Δv = Δt M⁻¹ (f + Δt ∂f/∂x v)` multiplied by
//! `M`, so the matrix is symmetric. `K` and `D` are assembled in the definite mode so the matrix stays SPD;
//! the previous `Δv` warm-starts CG. Cost: one force and Jacobian evaluation and one linear solve per step.

use ressort_sparse::{CgParams, LinearOperator};

use crate::error::StepError;
use crate::math::Real;
use crate::state::State;
use crate::system::Mechanical;

use super::super::{Contact, LinearSolverKind, StepReport};
use super::mechanical::MechanicalSolve;

/// One linearised implicit Euler step.
pub fn step_baraff_witkin(
    solve: &mut MechanicalSolve,
    system: &dyn Mechanical,
    state: &mut State,
    dt: Real,
    contacts: &[Contact],
    (solver, cg): (LinearSolverKind, CgParams),
) -> Result<StepReport, StepError> {
    system.total_forces(state, &mut solve.force);
    system.assemble_jacobian(state, &mut solve.jacobian);
    let mut resting = solve.filter_contacts(system, state, contacts);
    solve.assemble_matrix(system, dt);
    // b = Δt (f − Δt K v)
    LinearOperator::apply(&solve.jacobian.stiffness, state.dof_velocities(), &mut solve.scratch);
    for ((b, f), kv) in solve.rhs.iter_mut().zip(&solve.force).zip(&solve.scratch) {
        *b = dt * (*f - dt * *kv);
    }
    let (iterations, relative_residual) = solve.solve(system, solver, cg, state.time)?;
    state.add_to_velocities(&solve.solution, system.pinned());
    solve.contact_impulses(&mut resting);
    MechanicalSolve::friction(system, state, &resting);
    state.drift_with_velocities(dt, system.pinned());
    state.time += dt;
    Ok(StepReport {
        steps_accepted: 1,
        function_evaluations: 1,
        cg_iterations: iterations,
        cg_relative_residual: relative_residual,
        last_dt: dt,
        ..Default::default()
    })
}

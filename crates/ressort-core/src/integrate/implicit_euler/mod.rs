//! Implicit (backward) Euler, lecture §2 and §3, by whichever form the system offers:
//!
//! | system                         | method                        | what it does and costs                     |
//! |--------------------------------|-------------------------------|--------------------------------------------|
//! | linear `U' = AU + b`           | [`linear`]                    | exact: one LU per step size, one solve     |
//! | independent points (particles) | [`points`]                    | Newton per point on a 3×3 system           |
//! | mechanical, `newton`, 1 iter.  | [`baraff_witkin`] (default)   | one linearised solve (CG or Cholesky)      |
//! | mechanical, `newton`, k > 1    | [`newton`]                    | up to k Newton solves with a line search   |
//! | mechanical, `projective`       | [`projective`]                | k local–global iterations, constant factor |
//!
//! The mechanical solves share the matrix `M + Δt D + Δt² K`, its filtered solve and contact friction
//! ([`mechanical`]). Pinned points are removed by constraint filtering, never by stiff penalties.

mod baraff_witkin;
mod linear;
mod mechanical;
mod newton;
mod points;
mod projective;

pub use projective::ProjectiveSolver;

use ressort_sparse::CgParams;

use super::{Contact, ImplicitMethod, Integrator, IntegratorOptions, LinearSolverKind, StepReport};
use crate::error::StepError;
use crate::math::{DVec3, Real};
use crate::state::State;
use crate::system::{Mechanical, System};
use mechanical::MechanicalSolve;
use newton::NewtonLimits;

/// Backward Euler.
pub struct ImplicitEuler {
    cg: CgParams,
    solver: LinearSolverKind,
    method: ImplicitMethod,
    newton: NewtonLimits,
    projective_iterations: usize,
    chebyshev_rho: Real,
    projective: Option<ProjectiveSolver>,
    mechanical: Option<MechanicalSolve>,
    linear: linear::LinearStep,
    /// A warm start and the direct solves still due, restored from a checkpoint, used by the next
    /// mechanical step.
    restored_warm_start: Option<(Vec<DVec3>, u32)>,
    /// Resting contacts of the next step (see [`Integrator::set_contacts`]).
    contacts: Vec<Contact>,
}

impl ImplicitEuler {
    pub fn new(options: &IntegratorOptions) -> Self {
        Self {
            cg: options.cg_params(),
            solver: options.linear_solver,
            method: options.implicit_method,
            newton: NewtonLimits { iterations: options.newton_iterations, tolerance: options.newton_tolerance },
            projective_iterations: options.projective_iterations,
            chebyshev_rho: options.chebyshev_rho,
            projective: None,
            mechanical: None,
            linear: linear::LinearStep::default(),
            restored_warm_start: None,
            contacts: Vec::new(),
        }
    }

    fn step_projective(
        &mut self,
        system: &dyn Mechanical,
        state: &mut State,
        dt: Real,
    ) -> Result<StepReport, StepError> {
        if self.projective.as_ref().is_none_or(|p| !p.factored_for(dt)) {
            let solver = ProjectiveSolver::new(system, dt)
                .map_err(|source| StepError::DirectSolve { time: state.time, source })?;
            self.projective = Some(solver);
        }
        let solver = self.projective.as_mut().expect("built above");
        solver.step(system, state, dt, self.projective_iterations, self.chebyshev_rho)?;
        Ok(StepReport { steps_accepted: 1, function_evaluations: 1, last_dt: dt, ..Default::default() })
    }

    fn step_mechanical(
        &mut self,
        system: &dyn Mechanical,
        state: &mut State,
        dt: Real,
    ) -> Result<StepReport, StepError> {
        let n = system.masses().len();
        let solve = self.mechanical.get_or_insert_with(|| MechanicalSolve::new(system));
        if let Some((dv, direct)) = self.restored_warm_start.take().filter(|(dv, _)| dv.len() == n) {
            solve.solution = dv;
            solve.direct_solves_left = direct;
        }
        let linear_solver = (self.solver, self.cg);
        if self.newton.iterations > 1 {
            newton::step_newton(solve, system, state, dt, &self.contacts, linear_solver, self.newton)
        } else {
            baraff_witkin::step_baraff_witkin(solve, system, state, dt, &self.contacts, linear_solver)
        }
    }
}

impl Integrator for ImplicitEuler {
    fn name(&self) -> &'static str {
        "implicit_euler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        if let Some(linear) = system.linear() {
            return self.linear.step(linear, state, dt);
        }
        if let Some(points) = system.independent_points() {
            return points::step_points(points, state, dt);
        }
        if let Some(mechanical) = system.mechanical() {
            // The points' solve moves the clock; without points, the clock moves alone.
            let report = if mechanical.masses().is_empty() {
                state.time += dt;
                StepReport { steps_accepted: 1, last_dt: dt, ..Default::default() }
            } else if self.method == ImplicitMethod::Projective {
                self.step_projective(mechanical, state, dt)?
            } else {
                self.step_mechanical(mechanical, state, dt)?
            };
            if let Some(rigid) = system.rigid_bodies() {
                // The bodies move on their own between contacts: each its own backward step.
                rigid.implicit_step(state, dt);
            }
            return Ok(report);
        }
        Err(StepError::Unsupported {
            integrator: "implicit_euler",
            reason: "the system offers neither a mechanical form (masses, forces, Jacobians) nor a linear form \
                     U' = AU + b"
                .into(),
        })
    }

    fn uses_contacts(&self) -> bool {
        true
    }

    fn set_contacts(&mut self, contacts: &[Contact]) {
        self.contacts.clear();
        self.contacts.extend_from_slice(contacts);
    }

    fn reset(&mut self) {
        self.mechanical = None;
        self.linear = linear::LinearStep::default();
        self.projective = None;
        self.restored_warm_start = None;
    }

    /// The warm start of CG (the previous `Δv`, flattened), then the direct solves still due after a
    /// fallback.
    fn checkpoint(&self) -> Vec<Real> {
        self.mechanical.as_ref().map_or_else(Vec::new, |m| {
            let mut words = crate::state::flat(&m.solution).to_vec();
            words.push(Real::from(m.direct_solves_left));
            words
        })
    }

    /// Reads [`Integrator::checkpoint`]'s words (a checkpoint of three words a point, written before the
    /// direct solves were carried, has none due).
    fn restore_checkpoint(&mut self, data: &[Real]) {
        let (warm, direct) = match data.len() % 3 {
            1 => (&data[..data.len() - 1], data[data.len() - 1] as u32),
            _ => (data, 0),
        };
        self.restored_warm_start = Some((warm.chunks_exact(3).map(DVec3::from_slice).collect(), direct));
    }
}

//! Implicit (backward) Euler, lecture §2 and §3.
//!
//! * **Linear form** `U' = A U + b`: solved exactly, `U^{k+1} = (I − Δt A)⁻¹ (U^k + Δt b)`. On free fall
//!   it gives `x_k = x₀ + kΔt v₀ + k(k+1)/2 Δt² g`: first order, below the parabola.
//! * **Mechanical form** `M ẍ = f(x, v)`: the linearised step of Baraff & Witkin (1998, eq. 16). With
//!   `K = −∂f/∂x` and `D = −∂f/∂v`, linearising `f(x + Δx, v + Δv)` with `Δx = Δt (v + Δv)` gives
//!
//!   ```text
//!   (M + Δt D + Δt² K) Δv = Δt (f − Δt K v),      v ← v + Δv,   x ← x + Δt v
//!   ```
//!
//!   which is the lecture's `(I − Δt M⁻¹ ∂f/∂v − Δt² M⁻¹ ∂f/∂x) Δv = Δt M⁻¹ (f + Δt ∂f/∂x v)` multiplied
//!   by `M`, so the matrix is symmetric. It is solved by PCG with a block-Jacobi preconditioner, or by a
//!   sparse Cholesky factorisation (`linear_solver = cholesky`); pinned points are removed by constraint
//!   filtering in both (their `Δv` is exactly zero), not by stiff penalties.
//!   `K` and `D` are assembled in [`JacobianMode::Definite`] so the matrix stays SPD. The previous `Δv`
//!   warm-starts CG.
//! * **Projective** (`implicit_method = projective`): springs by local projections and a constant factored
//!   matrix, see [`ProjectiveSolver`].
//! * **Particle systems** (independent points under force fields): each point's backward Euler equations
//!   `v₁ = v₀ + Δt a(x₀ + Δt v₁, v₁, t + Δt)`, `x₁ = x₀ + Δt v₁` solved by Newton's method on `v₁` with the
//!   3×3 matrix `I − Δt ∂a/∂v − Δt² ∂a/∂x`, from `v₁ = v₀`; one iteration is exact for fields linear in
//!   `x` and `v` (gravity, drag).

use ressort_sparse::{solve_cg, BlockCholesky, BlockJacobi, BlockMatrix, CgParams, CgWorkspace, Filter};

use super::{Contact, ImplicitMethod, Integrator, IntegratorOptions, LinearSolverKind, ProjectiveSolver, StepReport};
use crate::dense::{DenseLu, DenseMatrix};
use crate::error::StepError;
use crate::force_model::{ForceJacobian, JacobianMode};
use crate::linear_system::LinearSystem;
use crate::math::{DMat3, DVec3, Real};
use crate::mechanical_system::MechanicalSystem;
use crate::particles::ParticleDynamics;
use crate::state::State;
use crate::system::System;

/// Backward Euler.
pub struct ImplicitEuler {
    cg: CgParams,
    solver: LinearSolverKind,
    method: ImplicitMethod,
    projective_iterations: usize,
    chebyshev_rho: Real,
    projective: Option<ProjectiveSolver>,
    mechanical: Option<MechanicalScratch>,
    linear: Option<(Real, DenseLu)>,
    /// A warm start restored from a checkpoint, used by the next mechanical step.
    restored_warm_start: Option<Vec<DVec3>>,
    /// Resting contacts of the next step (see [`Integrator::set_contacts`]).
    contacts: Vec<Contact>,
}

struct MechanicalScratch {
    jacobian: ForceJacobian,
    matrix: BlockMatrix,
    preconditioner: BlockJacobi,
    filter: Filter,
    /// The pins alone; `filter` adds this step's contacts to it.
    pin_filter: Filter,
    /// Whether `filter` holds contacts (and must be rebuilt from `pin_filter`).
    filter_has_contacts: bool,
    workspace: CgWorkspace,
    cholesky: Option<BlockCholesky>,
    force: Vec<DVec3>,
    rhs: Vec<DVec3>,
    kv: Vec<DVec3>,
    dv: Vec<DVec3>,
}

impl ImplicitEuler {
    pub fn new(options: &IntegratorOptions) -> Self {
        Self {
            cg: options.cg_params(),
            solver: options.linear_solver,
            method: options.implicit_method,
            projective_iterations: options.projective_iterations,
            chebyshev_rho: options.chebyshev_rho,
            projective: None,
            mechanical: None,
            linear: None,
            restored_warm_start: None,
            contacts: Vec::new(),
        }
    }

    fn step_linear(&mut self, system: &LinearSystem, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        let a = system.matrix();
        if self.linear.as_ref().is_none_or(|(h, _)| !super::same_step(*h, dt)) {
            let mut m = DenseMatrix::zeros(a.size);
            for r in 0..a.size {
                for c in 0..a.size {
                    m.data[r * a.size + c] = Real::from(u8::from(r == c)) - dt * a.get(r, c);
                }
            }
            let lu = DenseLu::factor(&m).map_err(|_| StepError::SingularSystem { time: state.time, dt })?;
            self.linear = Some((dt, lu));
        }
        let (h, lu) = self.linear.as_ref().expect("factored above");
        let rhs: Vec<Real> = state.to_flat().iter().zip(system.offset()).map(|(u, b)| u + h * b).collect();
        state.set_from_flat(&lu.solve(&rhs));
        state.time += dt;
        Ok(StepReport { steps_accepted: 1, function_evaluations: 1, last_dt: dt, ..Default::default() })
    }

    fn step_projective(
        &mut self,
        system: &MechanicalSystem,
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
        system: &MechanicalSystem,
        state: &mut State,
        dt: Real,
    ) -> Result<StepReport, StepError> {
        let n = state.particle_count();
        let masses = system.particle_mass().expect("mechanical systems have masses");
        let scratch = self.mechanical.get_or_insert_with(|| {
            let mut filter = Filter::free(n);
            for i in (0..n).filter(|&i| system.is_pinned(i)) {
                filter.fix(i);
            }
            MechanicalScratch {
                jacobian: system.new_jacobian(JacobianMode::Definite),
                matrix: BlockMatrix::zeros(system.pattern().clone()),
                preconditioner: BlockJacobi::default(),
                pin_filter: filter.clone(),
                filter,
                filter_has_contacts: false,
                workspace: CgWorkspace::default(),
                cholesky: None,
                force: vec![DVec3::ZERO; n],
                rhs: vec![DVec3::ZERO; n],
                kv: vec![DVec3::ZERO; n],
                dv: vec![DVec3::ZERO; n],
            }
        });
        if let Some(dv) = self.restored_warm_start.take().filter(|dv| dv.len() == n) {
            scratch.dv = dv;
        }
        system.total_forces(state, &mut scratch.force);
        system.assemble_jacobian(state, &mut scratch.jacobian);
        // Resting contacts (not moving away, pushed into the collider) keep Δv·n = 0: the point slides on
        // the surface during the solve instead of being pushed back out after it.
        // Their friction acts after the solve (below).
        let mut resting: Vec<(Contact, Real)> = Vec::new();
        if scratch.filter_has_contacts || !self.contacts.is_empty() {
            scratch.filter.clone_from(&scratch.pin_filter);
            scratch.filter_has_contacts = false;
            for c in &self.contacts {
                if c.point >= n || system.is_pinned(c.point) {
                    continue;
                }
                let (v, f) = (state.particle_v[c.point], scratch.force[c.point]);
                if v.dot(c.normal) <= 0.0 && f.dot(c.normal) < 0.0 {
                    scratch.filter.constrain_to_plane(c.point, c.normal);
                    let warm = scratch.dv[c.point];
                    scratch.dv[c.point] = warm - warm.dot(c.normal) * c.normal;
                    scratch.filter_has_contacts = true;
                    resting.push((*c, 0.0));
                }
            }
        }

        // A = M + Δt D + Δt² K
        scratch.matrix.set_linear_combination(dt, &scratch.jacobian.damping, dt * dt, &scratch.jacobian.stiffness);
        let pattern = system.pattern().clone();
        for (i, m) in masses.iter().enumerate() {
            scratch.matrix.add_at(pattern.diagonal_slot(i), DMat3::from_diagonal(DVec3::splat(*m)));
        }
        // b = Δt (f − Δt K v)
        ressort_sparse::LinearOperator::apply(&scratch.jacobian.stiffness, &state.particle_v, &mut scratch.kv);
        for ((b, f), kv) in scratch.rhs.iter_mut().zip(&scratch.force).zip(&scratch.kv) {
            *b = dt * (*f - dt * *kv);
        }
        let time = state.time;
        let (iterations, relative_residual) = match self.solver {
            LinearSolverKind::Cg => {
                scratch.preconditioner.update(&scratch.matrix);
                let cg = solve_cg(
                    &scratch.matrix,
                    &scratch.rhs,
                    &mut scratch.dv,
                    &scratch.preconditioner,
                    &scratch.filter,
                    self.cg,
                    &mut scratch.workspace,
                )
                .map_err(|source| StepError::LinearSolve { time, source })?;
                (cg.iterations as u64, cg.relative_residual)
            }
            LinearSolverKind::Cholesky => {
                let direct = match &mut scratch.cholesky {
                    Some(direct) => direct,
                    slot => slot.insert(
                        BlockCholesky::new(&pattern).map_err(|source| StepError::DirectSolve { time, source })?,
                    ),
                };
                direct
                    .factor(&scratch.matrix, &scratch.filter)
                    .and_then(|()| direct.solve(&scratch.rhs, &scratch.filter, &mut scratch.dv))
                    .map_err(|source| StepError::DirectSolve { time, source })?;
                (0, 0.0)
            }
        };

        for i in 0..n {
            if !system.is_pinned(i) {
                state.particle_v[i] += scratch.dv[i];
            }
        }
        // Coulomb friction on resting contacts, with the impulse the constraint applied in the solve,
        // `J = (A Δv − b)·n` (Baraff & Witkin 1998, §5.3: what the filter removed from the residual): the
        // tangential velocity loses at most μ J / m, and stops when that is enough (static friction); the
        // normal velocity (≤ 0: the constraint kept it) is removed.
        if !resting.is_empty() {
            ressort_sparse::LinearOperator::apply(&scratch.matrix, &scratch.dv, &mut scratch.kv);
            for (c, impulse) in &mut resting {
                *impulse = ((scratch.kv[c.point] - scratch.rhs[c.point]).dot(c.normal)).max(0.0);
            }
        }
        for (c, impulse) in &resting {
            let v = state.particle_v[c.point];
            let vt = v - v.dot(c.normal) * c.normal;
            let speed = vt.length();
            let budget = c.friction * impulse / masses[c.point];
            let keep = if speed > 0.0 { (1.0 - budget / speed).max(0.0) } else { 0.0 };
            // The contact is inelastic: what is left of the approaching normal velocity goes too.
            state.particle_v[c.point] = keep * vt;
        }
        for i in 0..n {
            if !system.is_pinned(i) {
                state.particle_x[i] += dt * state.particle_v[i];
            }
        }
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
}

impl Integrator for ImplicitEuler {
    fn name(&self) -> &'static str {
        "implicit_euler"
    }

    fn order(&self) -> u32 {
        1
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        if let Some(linear) = system.as_linear() {
            return self.step_linear(linear, state, dt);
        }
        if let Some(particles) = system.as_particles() {
            return step_particles(particles, state, dt);
        }
        if let Some(mechanical) = system.as_mechanical() {
            if self.method == ImplicitMethod::Projective {
                return self.step_projective(mechanical, state, dt);
            }
            return self.step_mechanical(mechanical, state, dt);
        }
        Err(StepError::Unsupported {
            integrator: "implicit_euler",
            reason: "the system offers neither a mechanical form (masses, forces, Jacobians) nor a linear form \
                     U' = AU + b"
                .into(),
        })
    }

    fn set_contacts(&mut self, contacts: &[Contact]) {
        self.contacts.clear();
        self.contacts.extend_from_slice(contacts);
    }

    fn reset(&mut self) {
        self.mechanical = None;
        self.linear = None;
        self.projective = None;
        self.restored_warm_start = None;
    }

    /// The warm start of CG: the previous `Δv`, flattened.
    fn checkpoint(&self) -> Vec<Real> {
        self.mechanical.as_ref().map_or_else(Vec::new, |m| crate::state::flat(&m.dv).to_vec())
    }

    fn restore_checkpoint(&mut self, data: &[Real]) {
        self.restored_warm_start = Some(data.chunks_exact(3).map(DVec3::from_slice).collect());
    }
}

/// Newton iterations per particle before a step is declared unsolvable.
const PARTICLE_NEWTON_ITERATIONS: usize = 20;

/// Backward Euler on independent particles (see the module documentation).
fn step_particles(dynamics: &ParticleDynamics, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
    let t1 = state.time + dt;
    let mut evaluations: u64 = 0;
    for (x, v) in state.particle_x.iter_mut().zip(state.particle_v.iter_mut()) {
        let (x0, v0) = (*x, *v);
        let mut v1 = v0;
        let mut converged = false;
        for _ in 0..PARTICLE_NEWTON_ITERATIONS {
            evaluations += 1;
            let residual = v1 - v0 - dt * dynamics.acceleration(x0 + dt * v1, v1, t1);
            if residual.length() <= 1e-13 * (1.0 + v1.length()) {
                converged = true;
                break;
            }
            let (ax, av) = dynamics.jacobian(x0 + dt * v1, v1, t1);
            let matrix = DMat3::IDENTITY - dt * av - (dt * dt) * ax;
            if matrix.determinant().abs() < 1e-300 {
                return Err(StepError::SingularSystem { time: state.time, dt });
            }
            v1 -= matrix.inverse() * residual;
        }
        if !converged {
            return Err(StepError::SingularSystem { time: state.time, dt });
        }
        *v = v1;
        *x = x0 + dt * v1;
    }
    state.time = t1;
    Ok(StepReport { steps_accepted: 1, function_evaluations: evaluations, last_dt: dt, ..Default::default() })
}

//! What the Newton-type solves of a mechanical step share: the matrix `A = M + Δt D + Δt² K` on the system's
//! pattern, its solve by PCG or sparse Cholesky with held points (and resting contacts) removed by
//! constraint filtering (Baraff & Witkin 1998, §5.3), and Coulomb friction on resting contacts.

use ressort_sparse::{
    solve_cg, BlockCholesky, BlockJacobi, BlockMatrix, CgError, CgParams, CgWorkspace, Filter, LinearOperator,
};

use crate::error::StepError;
use crate::force_model::{ForceJacobian, JacobianMode};
use crate::math::{DMat3, DVec3, Real};
use crate::state::State;
use crate::system::Mechanical;

use super::super::options::AUTO_DIRECT_AFTER_ITERATIONS;
use super::super::{Contact, LinearSolverKind};

/// The matrix, solvers and scratch of mechanical steps, built once per system.
pub struct MechanicalSolve {
    pub jacobian: ForceJacobian,
    pub matrix: BlockMatrix,
    preconditioner: BlockJacobi,
    pub filter: Filter,
    /// The pins alone; `filter` adds this step's contacts to it.
    pin_filter: Filter,
    /// Whether `filter` holds contacts (and must be rebuilt from `pin_filter`).
    filter_has_contacts: bool,
    workspace: CgWorkspace,
    cholesky: Option<BlockCholesky>,
    pub force: Vec<DVec3>,
    pub rhs: Vec<DVec3>,
    pub scratch: Vec<DVec3>,
    /// The solution of the last solve (CG's warm start for the next).
    pub solution: Vec<DVec3>,
    /// Solves still to be done by Cholesky after CG fell back to it (see [`DIRECT_SOLVES_AFTER_FALLBACK`]).
    pub direct_solves_left: u32,
}

/// After CG reaches its iteration cap and falls back to Cholesky, this many solves that follow go to Cholesky
/// straight away (then CG is tried again): a system hard enough for CG at one step is so at the next, and
/// trying first would cost the whole iteration budget each time.
pub const DIRECT_SOLVES_AFTER_FALLBACK: u32 = 30;

/// A resting contact kept in the solve, with the normal impulse the constraint applied [N·s].
pub type RestingContact = (Contact, Real);

impl MechanicalSolve {
    pub fn new(system: &dyn Mechanical) -> Self {
        let n = system.masses().len();
        let mut filter = Filter::free(n);
        for i in (0..n).filter(|&i| system.is_pinned(i)) {
            filter.fix(i);
        }
        Self {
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
            scratch: vec![DVec3::ZERO; n],
            solution: vec![DVec3::ZERO; n],
            direct_solves_left: 0,
        }
    }

    /// Keeps the normal velocity of the `contacts` that rest (not moving away, pushed into the collider by
    /// `self.force`) out of the solve: such a point slides on the surface during the solve instead of being
    /// pushed back out after it. Returns them; their friction acts after the solve ([`Self::friction`]).
    pub fn filter_contacts(
        &mut self,
        system: &dyn Mechanical,
        state: &State,
        contacts: &[Contact],
    ) -> Vec<RestingContact> {
        let n = self.force.len();
        let mut resting = Vec::new();
        if self.filter_has_contacts || !contacts.is_empty() {
            self.filter.clone_from(&self.pin_filter);
            self.filter_has_contacts = false;
            for c in contacts {
                if c.point >= n || system.is_pinned(c.point) {
                    continue;
                }
                let (v, f) = (state.dof_velocities()[c.point], self.force[c.point]);
                if v.dot(c.normal) <= 0.0 && f.dot(c.normal) < 0.0 {
                    self.filter.constrain_to_plane(c.point, c.normal);
                    let warm = self.solution[c.point];
                    self.solution[c.point] = warm - warm.dot(c.normal) * c.normal;
                    self.filter_has_contacts = true;
                    resting.push((*c, 0.0));
                }
            }
        }
        resting
    }

    /// `A ← M + Δt D + Δt² K` from `self.jacobian`.
    pub fn assemble_matrix(&mut self, system: &dyn Mechanical, dt: Real) {
        self.matrix.set_linear_combination(dt, &self.jacobian.damping, dt * dt, &self.jacobian.stiffness);
        let pattern = system.pattern().clone();
        for (i, m) in system.masses().iter().enumerate() {
            self.matrix.add_at(pattern.diagonal_slot(i), DMat3::from_diagonal(DVec3::splat(*m)));
        }
    }

    /// `A · solution = rhs` on the filtered space, from the current `solution`; returns the CG iterations and
    /// final relative residual (0 and 0 for Cholesky).
    pub fn solve(
        &mut self,
        system: &dyn Mechanical,
        solver: LinearSolverKind,
        cg: CgParams,
        time: Real,
    ) -> Result<(u64, Real), StepError> {
        match solver {
            LinearSolverKind::Cg | LinearSolverKind::Auto if self.direct_solves_left > 0 => {
                self.direct_solves_left -= 1;
                self.solve_direct(system, time).map(|()| (0, 0.0))
            }
            LinearSolverKind::Cg | LinearSolverKind::Auto => {
                self.preconditioner.update(&self.matrix);
                let result = solve_cg(
                    &self.matrix,
                    &self.rhs,
                    &mut self.solution,
                    &self.preconditioner,
                    &self.filter,
                    cg,
                    &mut self.workspace,
                );
                match result {
                    Ok(report) => {
                        // A hard solve for CG is followed by hard ones: `auto` takes the direct solve for them.
                        if solver == LinearSolverKind::Auto && report.iterations > AUTO_DIRECT_AFTER_ITERATIONS {
                            self.direct_solves_left = DIRECT_SOLVES_AFTER_FALLBACK;
                        }
                        Ok((report.iterations as u64, report.relative_residual))
                    }
                    // CG that runs out of iterations on a well-posed (positive definite) system falls back to
                    // the direct solve rather than giving up: the step is the same, only its cost differs. The
                    // iterations spent are counted; the next solves go to Cholesky first.
                    Err(CgError::NoConvergence { iterations, .. }) => {
                        self.solution.fill(DVec3::ZERO);
                        self.direct_solves_left = DIRECT_SOLVES_AFTER_FALLBACK;
                        self.solve_direct(system, time).map(|()| (iterations as u64, 0.0))
                    }
                    Err(source) => Err(StepError::LinearSolve { time, source }),
                }
            }
            LinearSolverKind::Cholesky => self.solve_direct(system, time).map(|()| (0, 0.0)),
        }
    }

    /// `A · solution = rhs` by sparse Cholesky (symbolic factorisation once, numeric every call).
    fn solve_direct(&mut self, system: &dyn Mechanical, time: Real) -> Result<(), StepError> {
        let direct = match &mut self.cholesky {
            Some(direct) => direct,
            slot => slot.insert(
                BlockCholesky::new(system.pattern()).map_err(|source| StepError::DirectSolve { time, source })?,
            ),
        };
        direct
            .factor(&self.matrix, &self.filter)
            .and_then(|()| direct.solve(&self.rhs, &self.filter, &mut self.solution))
            .map_err(|source| StepError::DirectSolve { time, source })
    }

    /// The normal impulse each resting contact's constraint applied in the last solve, `J = (A x − b)·n`
    /// (what the filter removed from the residual).
    pub fn contact_impulses(&mut self, resting: &mut [RestingContact]) {
        if resting.is_empty() {
            return;
        }
        LinearOperator::apply(&self.matrix, &self.solution, &mut self.scratch);
        for (c, impulse) in resting {
            *impulse = ((self.scratch[c.point] - self.rhs[c.point]).dot(c.normal)).max(0.0);
        }
    }

    /// Coulomb friction on resting contacts with the impulse their constraint applied: the tangential velocity
    /// loses at most μ J / m, and stops when that is enough (static friction); the contact is inelastic, so
    /// what is left of the approaching normal velocity goes too.
    pub fn friction(system: &dyn Mechanical, state: &mut State, resting: &[RestingContact]) {
        let masses = system.masses();
        let velocities = state.dof_velocities_mut();
        for (c, impulse) in resting {
            let v = velocities[c.point];
            let vt = v - v.dot(c.normal) * c.normal;
            let speed = vt.length();
            let budget = c.friction * impulse / masses[c.point];
            let keep = if speed > 0.0 { (1.0 - budget / speed).max(0.0) } else { 0.0 };
            velocities[c.point] = keep * vt;
        }
    }
}

//! Projective dynamics for springs: implicit Euler as a local–global minimisation (Liu et al. 2013, "Fast
//! simulation of mass-spring systems"; Bouaziz et al. 2014, "Projective dynamics").
//!
//! Implicit Euler's position update minimises
//!
//! ```text
//! g(x) = 1/(2h²) ‖x − y‖²_M + Σ_s ½ k_s (|x_j − x_i| − L_s)²,    y = xₙ + h vₙ + h² M⁻¹ f_ext(xₙ, vₙ)
//! ```
//!
//! Writing each spring term as `min_{|p_s| = L_s} ½ k_s ‖(x_j − x_i) − p_s‖²` splits it in two steps:
//! *local*, `p_s = L_s (x_j − x_i)/|x_j − x_i|` for every spring; *global*, the linear system
//! `(M/h² + L) x = M y/h² + Σ_s k_s A_sᵀ p_s` with the spring Laplacian `L = Σ k_s A_sᵀ A_s`. The matrix is
//! constant for a fixed step, so it is factored once (sparse Cholesky) and each iteration costs one
//! back-substitution. Every iteration lowers `g`; a fixed number is run (the scene's `iterations`). Then
//! `v = (x − xₙ)/h`.
//!
//! What it approximates: spring damping is left out (implicit Euler's own numerical damping remains);
//! forces other than springs (gravity, drag) are explicit, in `y`; with few iterations springs are softer
//! than with Newton's full solve. Newton (Baraff–Witkin) is the better choice for damping along springs,
//! very stiff forces that are not springs, or when CG's accuracy matters more than speed.

use ressort_sparse::{BlockCholesky, BlockMatrix, Filter};

use crate::error::StepError;
use crate::math::{DMat3, DVec3, Real};
use crate::mechanical_system::MechanicalSystem;
use crate::state::State;

/// The factored global matrix and scratch, for one step size.
pub struct ProjectiveSolver {
    dt: Real,
    filter: Filter,
    matrix: BlockMatrix,
    cholesky: BlockCholesky,
    y: Vec<DVec3>,
    x: Vec<DVec3>,
    rhs: Vec<DVec3>,
    ax: Vec<DVec3>,
    dx: Vec<DVec3>,
    force: Vec<DVec3>,
}

impl ProjectiveSolver {
    /// Assembles and factors `M/h² + L` for `system` at step `dt`.
    pub fn new(system: &MechanicalSystem, dt: Real) -> Result<Self, ressort_sparse::CholeskyError> {
        let pattern = system.pattern().clone();
        let n = pattern.row_count();
        let masses = crate::system::System::particle_mass(system).expect("mechanical systems have masses");
        let mut matrix = BlockMatrix::zeros(pattern.clone());
        for (i, m) in masses.iter().enumerate() {
            matrix.add_at(pattern.diagonal_slot(i), DMat3::IDENTITY * (m / (dt * dt)));
        }
        for springs in system.models().iter().filter_map(|m| m.as_springs()) {
            for (&[i, j], &k) in springs.ends().iter().zip(springs.stiffnesses()) {
                let block = DMat3::IDENTITY * k;
                let slot = |a, b| pattern.slot(a, b).expect("spring couplings are in the pattern");
                matrix.add_at(pattern.diagonal_slot(i), block);
                matrix.add_at(pattern.diagonal_slot(j), block);
                matrix.add_at(slot(i, j), -block);
                matrix.add_at(slot(j, i), -block);
            }
        }
        let mut filter = Filter::free(n);
        for i in (0..n).filter(|&i| system.is_pinned(i)) {
            filter.fix(i);
        }
        let mut cholesky = BlockCholesky::new(&pattern)?;
        cholesky.factor(&matrix, &filter)?;
        let zeros = vec![DVec3::ZERO; n];
        Ok(Self {
            dt,
            filter,
            matrix,
            cholesky,
            y: zeros.clone(),
            x: zeros.clone(),
            rhs: zeros.clone(),
            ax: zeros.clone(),
            dx: zeros.clone(),
            force: zeros,
        })
    }

    /// The step the matrix was factored for.
    pub fn dt(&self) -> Real {
        self.dt
    }

    /// One implicit Euler step of size `dt` (the factored one) with `iterations` local–global iterations.
    pub fn step(&mut self, system: &MechanicalSystem, state: &mut State, iterations: usize) -> Result<(), StepError> {
        let h = self.dt;
        let time = state.time;
        let masses = crate::system::System::particle_mass(system).expect("mechanical systems have masses");
        system.forces_other_than_springs(state, &mut self.force);
        for (i, (y, m)) in self.y.iter_mut().zip(masses).enumerate() {
            let (v, a) = if system.is_pinned(i) {
                (DVec3::ZERO, DVec3::ZERO)
            } else {
                (state.particle_v[i], self.force[i] / *m)
            };
            *y = state.particle_x[i] + h * v + h * h * a;
        }
        self.x.copy_from_slice(&self.y);
        for _ in 0..iterations {
            // Local: project every spring onto its rest length; global: rhs = M y/h² + Σ k A_sᵀ p_s.
            for (r, (y, m)) in self.rhs.iter_mut().zip(self.y.iter().zip(masses)) {
                *r = *y * (m / (h * h));
            }
            for springs in system.models().iter().filter_map(|m| m.as_springs()) {
                let parameters = springs.stiffnesses().iter().zip(springs.rest_lengths());
                for (&[i, j], (&k, &rest)) in springs.ends().iter().zip(parameters) {
                    let d = self.x[j] - self.x[i];
                    let length = d.length();
                    let p = if length > 0.0 { d * (rest / length) } else { DVec3::ZERO };
                    self.rhs[j] += k * p;
                    self.rhs[i] -= k * p;
                }
            }
            // Solve A (x + Δx) = rhs for Δx with the pinned rows held (Δx = 0 there).
            ressort_sparse::LinearOperator::apply(&self.matrix, &self.x, &mut self.ax);
            for (r, ax) in self.rhs.iter_mut().zip(&self.ax) {
                *r -= *ax;
            }
            self.cholesky
                .solve(&self.rhs, &self.filter, &mut self.dx)
                .map_err(|source| StepError::DirectSolve { time, source })?;
            for (x, dx) in self.x.iter_mut().zip(&self.dx) {
                *x += *dx;
            }
        }
        for i in 0..self.x.len() {
            if system.is_pinned(i) {
                continue;
            }
            state.particle_v[i] = (self.x[i] - state.particle_x[i]) / h;
            state.particle_x[i] = self.x[i];
        }
        state.time += h;
        Ok(())
    }
}

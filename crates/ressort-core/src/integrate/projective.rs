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
//! constant for a fixed step, so it is factored once (a scalar sparse Cholesky: the matrix is a scalar
//! one times the 3×3 identity, so x, y and z are solved together against one `n × n` factor) and each
//! iteration costs one back-substitution. Every iteration lowers `g`; a fixed number is run (the scene's `iterations`). Then
//! `v = (x − xₙ)/h`.
//!
//! What it approximates: spring damping is left out (implicit Euler's own numerical damping remains);
//! forces other than springs (gravity, drag) are explicit, in `y`; with few iterations springs are softer
//! than with Newton's full solve. Newton (Baraff–Witkin) is the better choice for damping along springs,
//! very stiff forces that are not springs, or when CG's accuracy matters more than speed.

use ressort_sparse::ScalarCholesky;

use crate::error::StepError;
use crate::math::{DVec3, Real};
use crate::mechanical_system::MechanicalSystem;
use crate::state::State;

/// The factored global matrix and scratch, for one step size.
pub struct ProjectiveSolver {
    dt: Real,
    cholesky: ScalarCholesky,
    y: Vec<DVec3>,
    x: Vec<DVec3>,
    rhs: Vec<DVec3>,
    solved: Vec<DVec3>,
    force: Vec<DVec3>,
}

impl ProjectiveSolver {
    /// Assembles and factors `M/h² + L` for `system` at step `dt`.
    pub fn new(system: &MechanicalSystem, dt: Real) -> Result<Self, ressort_sparse::CholeskyError> {
        let masses = crate::system::System::particle_mass(system).expect("mechanical systems have masses");
        // The matrix is a scalar one times the 3×3 identity: factor the scalar matrix (pinned rows eliminated).
        let mut diagonal: Vec<Real> = masses.iter().map(|m| m / (dt * dt)).collect();
        let mut couplings = Vec::new();
        for springs in system.models().iter().filter_map(|m| m.as_springs()) {
            for (&[i, j], &k) in springs.ends().iter().zip(springs.stiffnesses()) {
                diagonal[i] += k;
                diagonal[j] += k;
                couplings.push((i, j, -k));
            }
        }
        let cholesky = ScalarCholesky::new(&diagonal, &couplings, system.pinned())?;
        let zeros = vec![DVec3::ZERO; masses.len()];
        Ok(Self {
            dt,
            cholesky,
            y: zeros.clone(),
            x: zeros.clone(),
            rhs: zeros.clone(),
            solved: zeros.clone(),
            force: zeros,
        })
    }

    /// Whether the matrix was factored for a step of `dt` (see [`super::same_step`]).
    pub fn factored_for(&self, dt: Real) -> bool {
        super::same_step(self.dt, dt)
    }

    /// One implicit Euler step with `iterations` local–global iterations: of the factored size, the clock
    /// advanced by `dt` (equal to it but for rounding, see [`Self::factored_for`]).
    pub fn step(
        &mut self,
        system: &MechanicalSystem,
        state: &mut State,
        dt: Real,
        iterations: usize,
    ) -> Result<(), StepError> {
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
        let pinned = system.pinned();
        for _ in 0..iterations {
            // Local: project every spring onto its rest length; global: rhs = M y/h² + Σ k A_sᵀ p_s, with the
            // couplings to pinned points (whose positions are known) moved to the right-hand side.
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
                    if pinned[j] {
                        self.rhs[i] += k * self.x[j];
                    }
                    if pinned[i] {
                        self.rhs[j] += k * self.x[i];
                    }
                }
            }
            self.cholesky
                .solve(&self.rhs, &mut self.solved)
                .map_err(|source| StepError::DirectSolve { time, source })?;
            for ((x, solved), &is_pinned) in self.x.iter_mut().zip(&self.solved).zip(pinned) {
                if !is_pinned {
                    *x = *solved;
                }
            }
        }
        for i in 0..self.x.len() {
            if system.is_pinned(i) {
                continue;
            }
            state.particle_v[i] = (self.x[i] - state.particle_x[i]) / h;
            state.particle_x[i] = self.x[i];
        }
        state.time += dt;
        Ok(())
    }
}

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
//! iteration costs one back-substitution. Every iteration lowers `g`; a fixed number is run (the scene's
//! `iterations`). Then `v = (x − xₙ)/h`.
//!
//! **Chebyshev acceleration** (Wang 2015, "A Chebyshev semi-iterative approach for accelerating projective
//! and position-based dynamics"): with `x̂ᵏ⁺¹` the local–global result from `xᵏ`,
//!
//! ```text
//! xᵏ⁺¹ = ωₖ₊₁ (x̂ᵏ⁺¹ − xᵏ⁻¹) + xᵏ⁻¹,   ω₁ = 1,  ω₂ = 2/(2 − ρ²),  ωₖ₊₁ = 4/(4 − ρ² ωₖ)
//! ```
//!
//! for an estimate `ρ` of the iteration's spectral radius (`chebyshev_rho`; 0 turns it off), after two
//! plain iterations (the first moves far from the inertial guess `y`, not at the asymptotic rate). An
//! extrapolation can overshoot: `g` is evaluated at each iterate (the local step has every spring length
//! already), and an iterate with a higher `g` than the one before is replaced by the plain local–global
//! result, which never raises `g`, and the acceleration starts over — so the accelerated iteration lowers
//! `g` at every iteration too.
//!
//! Pins are eliminated from the factored matrix exactly (their rows and columns become the identity, their
//! couplings move to the right-hand side). Collisions are **projected after the solve**, by the world's
//! `project` phase as for every integrator, not made constraints of the solve: the factor never changes
//! (no refactorisation when contacts come and go), and a point pressed into a collider is pushed out after
//! the step. The resting-contact filter of the Newton path is not used here.
//!
//! What it approximates: spring damping is left out (implicit Euler's own numerical damping remains);
//! forces other than springs (gravity, drag) are explicit, in `y`; with few iterations springs are softer
//! than with Newton's full solve. Newton (Baraff–Witkin) is the better choice for damping along springs,
//! very stiff forces that are not springs, or when CG's accuracy matters more than speed.

use ressort_sparse::ScalarCholesky;

use crate::error::StepError;
use crate::math::{DVec3, Real};
use crate::state::State;
use crate::system::Mechanical;

/// The factored global matrix and scratch, for one step size.
pub struct ProjectiveSolver {
    dt: Real,
    cholesky: ScalarCholesky,
    y: Vec<DVec3>,
    x: Vec<DVec3>,
    rhs: Vec<DVec3>,
    solved: Vec<DVec3>,
    previous: Vec<DVec3>,
    force: Vec<DVec3>,
}

impl ProjectiveSolver {
    /// Assembles and factors `M/h² + L` for `system` at step `dt`.
    pub fn new(system: &dyn Mechanical, dt: Real) -> Result<Self, ressort_sparse::CholeskyError> {
        let masses = system.masses();
        // The matrix is a scalar one times the 3×3 identity: factor the scalar matrix (pinned rows eliminated).
        let mut diagonal: Vec<Real> = masses.iter().map(|m| m / (dt * dt)).collect();
        let mut couplings = Vec::new();
        for springs in system.distance_terms() {
            for (&[i, j], &k) in springs.ends.iter().zip(springs.stiffness) {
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
            previous: zeros.clone(),
            force: zeros,
        })
    }

    /// Whether the matrix was factored for a step of `dt` (see [`super::super::same_step`]).
    pub fn factored_for(&self, dt: Real) -> bool {
        super::super::same_step(self.dt, dt)
    }

    /// One implicit Euler step with `iterations` local–global iterations, Chebyshev-accelerated for `rho > 0`:
    /// of the factored size, the clock advanced by `dt` (equal to it but for rounding, see
    /// [`Self::factored_for`]).
    pub fn step(
        &mut self,
        system: &dyn Mechanical,
        state: &mut State,
        dt: Real,
        iterations: usize,
        rho: Real,
    ) -> Result<(), StepError> {
        let h = self.dt;
        let masses = system.masses();
        system.forces_other_than_distance_terms(state, &mut self.force);
        for (i, (y, m)) in self.y.iter_mut().zip(masses).enumerate() {
            let (v, a) = if system.is_pinned(i) {
                (DVec3::ZERO, DVec3::ZERO)
            } else {
                (state.dof_velocities()[i], self.force[i] / *m)
            };
            *y = state.dof_positions()[i] + h * v + h * h * a;
        }
        self.x.copy_from_slice(&self.y);
        self.previous.copy_from_slice(&self.y);
        let pinned = system.pinned();
        // Chebyshev's ω, and the iteration it started from (its ω₁ = 1 step).
        let (mut omega, mut since) = (1.0, 0);
        let mut objective = Real::INFINITY;
        for _ in 0..iterations {
            let mut current = self.local_step(system, masses, true);
            if current > objective && omega != 1.0 {
                // The extrapolation overshot: take the plain result (still in `solved`) and start over.
                self.take_plain_result(pinned);
                since = 0;
                current = self.local_step(system, masses, true);
            }
            objective = current;
            self.cholesky
                .solve(&self.rhs, &mut self.solved)
                .map_err(|source| StepError::DirectSolve { time: state.time, source })?;
            omega = match since {
                _ if rho <= 0.0 => 1.0,
                0 | 1 => 1.0,
                2 => 2.0 / (2.0 - rho * rho),
                _ => 4.0 / (4.0 - rho * rho * omega),
            };
            since += 1;
            for (((x, previous), solved), &is_pinned) in
                self.x.iter_mut().zip(self.previous.iter_mut()).zip(&self.solved).zip(pinned)
            {
                if !is_pinned {
                    let next = omega * (*solved - *previous) + *previous;
                    *previous = *x;
                    *x = next;
                }
            }
        }
        if omega != 1.0 && self.local_step(system, masses, false) > objective {
            self.take_plain_result(pinned);
        }
        state.move_to(&self.x, h, pinned);
        state.time += dt;
        Ok(())
    }

    /// Replaces the accelerated iterate by the plain local–global result it was extrapolated from (still in
    /// `solved`), and restarts the extrapolation from it.
    fn take_plain_result(&mut self, pinned: &[bool]) {
        for ((x, solved), &is_pinned) in self.x.iter_mut().zip(&self.solved).zip(pinned) {
            if !is_pinned {
                *x = *solved;
            }
        }
        self.previous.copy_from_slice(&self.x);
    }

    /// The local step at `x`: projects every spring onto its rest length and, when `assemble`, builds the
    /// global right-hand side `M y/h² + Σ k A_sᵀ p_s` (couplings to pinned points, whose positions are known,
    /// moved to it). Returns the objective `g(x)` of the module documentation, from the same lengths.
    fn local_step(&mut self, system: &dyn Mechanical, masses: &[Real], assemble: bool) -> Real {
        let h2 = self.dt * self.dt;
        let pinned = system.pinned();
        let mut inertia = 0.0;
        for (((r, y), x), (m, &is_pinned)) in
            self.rhs.iter_mut().zip(&self.y).zip(&self.x).zip(masses.iter().zip(pinned))
        {
            *r = *y * (m / h2);
            if !is_pinned {
                inertia += m * (*x - *y).length_squared();
            }
        }
        let mut potential = 0.0;
        for springs in system.distance_terms() {
            let parameters = springs.stiffness.iter().zip(springs.rest_lengths);
            for (&[i, j], (&k, &rest)) in springs.ends.iter().zip(parameters) {
                let d = self.x[j] - self.x[i];
                let length = d.length();
                potential += k * (length - rest) * (length - rest);
                if !assemble {
                    continue;
                }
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
        0.5 * (inertia / h2 + potential)
    }
}

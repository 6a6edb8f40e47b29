//! The time integrators of the lecture (§2), one file each, every one usable on every [`System`].
//!
//! | name               | order | evaluations per step | notes                                        |
//! |--------------------|-------|----------------------|----------------------------------------------|
//! | `explicit_euler`   | 1     | 1                    | `u ← u + Δt F(u)`                            |
//! | `symplectic_euler` | 1     | 1                    | `v ← v + Δt a(x, v)`, then `x ← x + Δt v`    |
//! | `implicit_euler`   | 1     | 1 + CG (per Newton)  | exact for `U' = AU + b`; Newton else         |
//! | `midpoint`         | 2     | 2                    | RK2, exact on free fall                      |
//! | `rk4`              | 4     | 4                    | classic Runge–Kutta                          |
//! | `rk45`             | 5(4)  | 6 (FSAL)             | Dormand–Prince, adaptive                     |
//! | `step_doubling`    | base  | 3 × base             | one Δt step against two Δt/2 steps, adaptive |

mod adaptive;
mod dormand_prince;
mod explicit_euler;
mod implicit_euler;
mod midpoint;
mod options;
mod rk4;
mod step_doubling;
mod symplectic_euler;

pub use dormand_prince::DormandPrince;
pub use explicit_euler::ExplicitEuler;
pub use implicit_euler::ImplicitEuler;
pub use implicit_euler::ProjectiveSolver;
pub use midpoint::Midpoint;
pub use options::{
    ImplicitMethod, IntegratorKind, IntegratorOptions, LinearSolverKind, OptionError, DEFAULT_CHEBYSHEV_RHO,
};
pub use rk4::Rk4;
pub use step_doubling::StepDoubling;
pub use symplectic_euler::SymplecticEuler;

use crate::error::StepError;
use crate::math::Real;
use crate::state::State;
use crate::system::System;

/// Whether a matrix factored for a step of `factored` serves a step of `dt`: equal but for rounding. A fixed
/// step lands on the time grid by shortening the last step of a frame to what remains, which differs from
/// `dt` in the last bits; refactoring for that would cost a factorisation a frame and change nothing.
pub(crate) fn same_step(factored: Real, dt: Real) -> bool {
    (factored - dt).abs() <= 1e-9 * factored
}

/// What one call to [`Integrator::step`] did. Reports add up with [`StepReport::merge`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Internal steps taken and kept.
    pub steps_accepted: u64,
    /// Internal steps tried and thrown away by an adaptive scheme.
    pub steps_rejected: u64,
    /// Evaluations of the right-hand side `F(t, u)` (or of the forces, for implicit Euler).
    pub function_evaluations: u64,
    /// Conjugate-gradient iterations (implicit Euler).
    pub cg_iterations: u64,
    /// Largest final relative CG residual among the solves.
    pub cg_relative_residual: Real,
    /// Size of the last internal step taken [s].
    pub last_dt: Real,
}

impl StepReport {
    /// Adds `other` into `self`.
    pub fn merge(&mut self, other: &StepReport) {
        self.steps_accepted += other.steps_accepted;
        self.steps_rejected += other.steps_rejected;
        self.function_evaluations += other.function_evaluations;
        self.cg_iterations += other.cg_iterations;
        self.cg_relative_residual = self.cg_relative_residual.max(other.cg_relative_residual);
        if other.last_dt > 0.0 {
            self.last_dt = other.last_dt;
        }
    }
}

/// Adaptive schemes log at most this many internal steps (the first ones), so memory stays bounded.
pub const STEP_LOG_CAPACITY: usize = 100_000;

/// One internal step tried by an adaptive integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLogEntry {
    /// Time at the start of the step [s].
    pub time: Real,
    /// Step size tried [s].
    pub dt: Real,
    /// Error estimate (weighted RMS for `rk45`, `‖u₁ − u₂‖∞` for `step_doubling`).
    pub error: Real,
    /// Whether the step was kept.
    pub accepted: bool,
}

/// A point resting on a collider: its index, the collider's outward unit normal there and the Coulomb
/// coefficient of the pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    pub point: usize,
    pub normal: crate::math::DVec3,
    pub friction: Real,
}

/// A time integrator.
///
/// An instance serves one system: it may cache what it learned of it (implicit Euler's factorisation and
/// pattern, Dormand–Prince's last stage for FSAL, the adaptive step size). Call [`Integrator::reset`]
/// whenever the system or the state changes outside the integrator (collision response, births, a new
/// system).
pub trait Integrator: Send + Sync {
    /// The scheme's name, as in scene files and the Python API.
    fn name(&self) -> &'static str;

    /// Order of accuracy of the scheme.
    fn order(&self) -> u32;

    /// Advances `state` by exactly `dt`: one step for a fixed-step scheme, as many internal steps as the
    /// error control needs for an adaptive one (the last one clipped to land on `state.time + dt`).
    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError>;

    /// Drops caches (step size, factorisation, warm start) after the state's layout changed.
    fn reset(&mut self);

    /// The state was changed outside the integrator (collision response) but its layout was not: drop
    /// what was derived from the old state (Dormand–Prince's first stage), keep the step size.
    fn state_changed(&mut self) {}

    /// Whether the scheme keeps resting contacts in its solve ([`Integrator::set_contacts`]), so the world's
    /// contacts phase finds them before each step. Implicit Euler does (Baraff–Witkin constraint
    /// filtering); the other schemes leave contacts to the collision phase.
    fn uses_contacts(&self) -> bool {
        false
    }

    /// Resting contacts for the next step: point `i` lies on a collider whose outward normal there is `n`.
    fn set_contacts(&mut self, _contacts: &[Contact]) {}

    /// Whether one step is symplectic Euler's `v ← v + Δt a(x, v)`, then `x ← x + Δt v`: a kernel that does
    /// exactly that in one sweep (the fused particle step) may take its place.
    fn is_kick_drift(&self) -> bool {
        false
    }

    /// What the integrator carries from one call to the next (step size, warm start), as numbers, so a
    /// resumed run continues bit for bit like an uninterrupted one.
    fn checkpoint(&self) -> Vec<Real> {
        Vec::new()
    }

    /// Restores what [`Integrator::checkpoint`] returned.
    fn restore_checkpoint(&mut self, _data: &[Real]) {}

    /// Internal steps tried so far, for adaptive schemes that keep a log.
    fn step_log(&self) -> &[StepLogEntry] {
        &[]
    }
}

/// Builds the integrator `kind` with `options` (already validated by [`IntegratorOptions::validate`]).
pub fn build_integrator(kind: IntegratorKind, options: &IntegratorOptions) -> Result<Box<dyn Integrator>, OptionError> {
    options.validate(kind)?;
    Ok(match kind {
        IntegratorKind::ExplicitEuler => Box::new(ExplicitEuler::default()),
        IntegratorKind::SymplecticEuler => Box::new(SymplecticEuler::default()),
        IntegratorKind::ImplicitEuler => Box::new(ImplicitEuler::new(options)),
        IntegratorKind::Midpoint => Box::new(Midpoint::default()),
        IntegratorKind::Rk4 => Box::new(Rk4::default()),
        IntegratorKind::Rk45 => Box::new(DormandPrince::new(options.clone())),
        IntegratorKind::StepDoubling => {
            let base = build_integrator(options.base, options)?;
            Box::new(StepDoubling::new(base, options))
        }
    })
}

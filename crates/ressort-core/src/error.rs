//! Errors of a step, each naming when and where it happened and what to try instead.

use ressort_sparse::{CgError, CholeskyError};

use crate::math::Real;
use crate::state::{ElementKind, NonFiniteAt};

/// Why a step failed. `advice`, when present, is a suggested fix (a time step or another integrator)
/// filled in by the driver that knows the system's stiffness.
#[derive(Clone, Debug, PartialEq)]
pub enum StepError {
    /// A position, velocity or right-hand side became NaN or infinite.
    NonFinite { time: Real, at: NonFiniteAt, advice: Option<String> },
    /// A position or velocity beyond `bound` (m, m/s): finite, but a thousand times beyond any valid scene,
    /// so the run has blown up (and a float32 frame would lose it).
    Runaway { time: Real, at: NonFiniteAt, bound: Real, advice: Option<String> },
    /// Energy grew far beyond what the system can gain: the integrator is unstable at this step.
    /// `particle` is the fastest point of the failed state, where the blow-up shows first.
    Unstable { time: Real, energy: Real, initial_energy: Real, particle: usize, advice: Option<String> },
    /// The adaptive step fell below `dt_min` (or below the precision of `time`) while the error stayed
    /// above tolerance; `error_norm` is the last estimate, when a step was tried at that size.
    StepTooSmall { time: Real, dt: Real, dt_min: Real, error_norm: Option<Real> },
    /// Too many consecutive rejected steps.
    TooManyRejections { time: Real, dt: Real, rejections: usize },
    /// More internal steps than `max_steps` in one call.
    TooManySteps { time: Real, max_steps: usize },
    /// Implicit Euler's iterative linear solve failed.
    LinearSolve { time: Real, source: CgError },
    /// Implicit Euler's direct linear solve failed.
    DirectSolve { time: Real, source: CholeskyError },
    /// `I − Δt A` is singular for the linear form.
    SingularSystem { time: Real, dt: Real },
    /// The integrator cannot run on this system.
    Unsupported { integrator: &'static str, reason: String },
}

impl StepError {
    /// Simulated time at which the step failed [s], when one applies.
    pub fn time(&self) -> Option<Real> {
        match *self {
            Self::NonFinite { time, .. }
            | Self::Runaway { time, .. }
            | Self::Unstable { time, .. }
            | Self::StepTooSmall { time, .. }
            | Self::TooManyRejections { time, .. }
            | Self::TooManySteps { time, .. }
            | Self::LinearSolve { time, .. }
            | Self::DirectSolve { time, .. }
            | Self::SingularSystem { time, .. } => Some(time),
            Self::Unsupported { .. } => None,
        }
    }

    /// The point the error is about, when there is one.
    pub fn particle(&self) -> Option<usize> {
        match self {
            Self::NonFinite { at, .. } | Self::Runaway { at, .. } => {
                (at.kind == ElementKind::Point).then_some(at.particle)
            }
            Self::Unstable { particle, .. } => Some(*particle),
            _ => None,
        }
    }

    /// The rigid body the error is about, when there is one.
    pub fn body(&self) -> Option<usize> {
        match self {
            Self::NonFinite { at, .. } | Self::Runaway { at, .. } => {
                (at.kind == ElementKind::Body).then_some(at.particle)
            }
            _ => None,
        }
    }

    /// Attaches a suggested fix to the errors that carry one.
    pub fn with_advice(mut self, text: String) -> Self {
        if let Self::NonFinite { advice, .. } | Self::Runaway { advice, .. } | Self::Unstable { advice, .. } = &mut self
        {
            *advice = Some(text);
        }
        self
    }
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let advice = |f: &mut std::fmt::Formatter<'_>, a: &Option<String>| match a {
            Some(a) => write!(f, "; {a}"),
            None => Ok(()),
        };
        match self {
            Self::NonFinite { time, at, advice: a } => {
                write!(f, "non-finite {} at {} {} at t = {time} s", at.quantity, at.kind.name(), at.particle)?;
                advice(f, a)
            }
            Self::Runaway { time, at, bound, advice: a } => {
                write!(
                    f,
                    "runaway: the {} of {} {} left ±{bound:e} at t = {time} s",
                    at.quantity,
                    at.kind.name(),
                    at.particle
                )?;
                advice(f, a)
            }
            Self::Unstable { time, energy, initial_energy, particle, advice: a } => {
                write!(
                    f,
                    "unstable: total energy grew from {initial_energy:.6e} J to {energy:.6e} J by t = {time} s \
                     (fastest point: {particle})"
                )?;
                advice(f, a)
            }
            Self::StepTooSmall { time, dt, dt_min, error_norm } => {
                write!(f, "step size {dt:e} s fell below dt_min = {dt_min:e} s at t = {time} s")?;
                if let Some(e) = error_norm {
                    write!(f, " with error norm {e:e}")?;
                }
                write!(
                    f,
                    ": the problem is stiff or discontinuous there (loosen rtol/atol, lower dt_min, or use implicit_euler)"
                )
            }
            Self::TooManyRejections { time, dt, rejections } => write!(
                f,
                "{rejections} consecutive rejected steps at t = {time} s (last dt = {dt:e} s): \
                 loosen the tolerances or use implicit_euler"
            ),
            Self::TooManySteps { time, max_steps } => write!(
                f,
                "more than max_steps = {max_steps} internal steps before t = {time} s: raise max_steps, loosen the \
                 tolerances, or use implicit_euler for a stiff system"
            ),
            Self::LinearSolve { time, source } => write!(f, "implicit Euler at t = {time} s: {source}"),
            Self::DirectSolve { time, source } => write!(f, "implicit Euler at t = {time} s: {source}"),
            Self::SingularSystem { time, dt } => {
                write!(f, "implicit Euler at t = {time} s: I − Δt·A is singular for Δt = {dt} s")
            }
            Self::Unsupported { integrator, reason } => write!(f, "{integrator} cannot run this system: {reason}"),
        }
    }
}

impl std::error::Error for StepError {}

//! Adaptive step doubling, exactly as the lecture (§2): from `u`, compute `u₁` = one step of `Δt` and
//! `u₂` = two steps of `Δt/2` with the base scheme; `e = ‖u₁ − u₂‖∞`. If `e > E_max`, halve `Δt` and
//! retry; otherwise keep `u₂` (the more accurate of the two) and, if `e < E_min`, double `Δt` for the
//! next step. With an explicit Euler base that is three evaluations per step. The loop over steps is the
//! shared [`AdaptiveController`].

use super::adaptive::{AdaptiveController, AdaptiveScheme};
use super::{Integrator, IntegratorOptions, StepLogEntry, StepReport};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{NonFiniteAt, State};
use crate::system::System;

/// Step doubling around any fixed-step scheme.
pub struct StepDoubling {
    controller: AdaptiveController,
    doubling: Doubling,
}

/// The base scheme, its two trial states and the lecture's tolerances.
struct Doubling {
    base: Box<dyn Integrator>,
    e_max: Real,
    e_min: Real,
    full: State,
    half: State,
}

impl StepDoubling {
    pub fn new(base: Box<dyn Integrator>, options: &IntegratorOptions) -> Self {
        let e_min = options.e_min_for(base.order());
        Self {
            controller: AdaptiveController::new(options),
            doubling: Doubling { base, e_max: options.e_max, e_min, full: State::default(), half: State::default() },
        }
    }
}

impl AdaptiveScheme for Doubling {
    /// The call's whole interval.
    fn initial_step(&mut self, _system: &dyn System, _state: &State, dt: Real, _report: &mut StepReport) -> Real {
        dt
    }

    /// `‖u₁ − u₂‖∞` over every unknown; infinite when either is non-finite.
    fn try_step(
        &mut self,
        system: &dyn System,
        state: &State,
        h: Real,
        report: &mut StepReport,
    ) -> Result<Real, StepError> {
        self.full.assign(state);
        report.merge(&self.base.step(system, &mut self.full, h)?);
        self.half.assign(state);
        report.merge(&self.base.step(system, &mut self.half, 0.5 * h)?);
        report.merge(&self.base.step(system, &mut self.half, 0.5 * h)?);
        Ok(State::max_abs_difference(&self.full, &self.half))
    }

    fn accepts(&self, error: Real) -> bool {
        error <= self.e_max
    }

    fn accept(&mut self, state: &mut State, time: Real) {
        self.half.time = time;
        std::mem::swap(state, &mut self.half);
    }

    /// Doubled below `E_min` (a clipped step keeps the proposal it was cut from if that is larger); otherwise
    /// the step just taken, unless it was clipped.
    fn grow(&self, h: Real, h_try: Real, error: Real, clipped: bool, _after_rejection: bool) -> Real {
        if error < self.e_min {
            (2.0 * h_try).max(if clipped { h } else { 0.0 })
        } else if clipped {
            h
        } else {
            h_try
        }
    }

    /// Halved.
    fn shrink(&self, h_try: Real, _error: Real) -> Real {
        0.5 * h_try
    }

    fn non_finite_at(&mut self, _: &dyn System, _: &State, _: Real, _finite: bool) -> Option<NonFiniteAt> {
        self.half.find_non_finite()
    }
}

impl Integrator for StepDoubling {
    fn name(&self) -> &'static str {
        "step_doubling"
    }

    fn order(&self) -> u32 {
        self.doubling.base.order()
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        self.controller.run(&mut self.doubling, system, state, dt, StepReport::default())
    }

    fn reset(&mut self) {
        self.controller.next_dt = None;
        self.doubling.base.reset();
    }

    fn state_changed(&mut self) {
        self.doubling.base.state_changed();
    }

    /// `[next_dt or NaN, base checkpoint…]`.
    fn checkpoint(&self) -> Vec<Real> {
        std::iter::once(self.controller.next_dt.unwrap_or(Real::NAN)).chain(self.doubling.base.checkpoint()).collect()
    }

    fn restore_checkpoint(&mut self, data: &[Real]) {
        self.controller.next_dt = data.first().copied().filter(|h| !h.is_nan());
        self.doubling.base.restore_checkpoint(data.get(1..).unwrap_or(&[]));
    }

    fn step_log(&self) -> &[StepLogEntry] {
        &self.controller.log
    }
}

//! The step-size controller both adaptive schemes share (Dormand–Prince and step doubling): land exactly on
//! the end of the call, clip the last step without letting it shrink the proposal for the next call, reject
//! and retry until the error is acceptable, and stop with a clear error when the step falls below `dt_min`,
//! a step is rejected `max_rejections` times in a row, or the call needs more than `max_steps` steps. Every
//! loop is bounded, so a call always returns.
//!
//! A scheme brings what is its own: how it tries a step and measures the error, whether an error is
//! acceptable, and how the step grows after an acceptance or shrinks after a rejection.

use super::{IntegratorOptions, StepLogEntry, StepReport, STEP_LOG_CAPACITY};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{NonFiniteAt, State};
use crate::system::System;

/// What an adaptive scheme brings to the [`AdaptiveController`].
pub(super) trait AdaptiveScheme {
    /// The step to start with when neither a previous call nor the options propose one.
    fn initial_step(&mut self, system: &dyn System, state: &State, dt: Real, report: &mut StepReport) -> Real;

    /// Tries a step of `h` from `state` (into the scheme's own trial state) and returns its error estimate.
    fn try_step(
        &mut self,
        system: &dyn System,
        state: &State,
        h: Real,
        report: &mut StepReport,
    ) -> Result<Real, StepError>;

    /// Whether an error estimate (never NaN: non-finite estimates come as infinity) is acceptable.
    fn accepts(&self, error: Real) -> bool;

    /// The trial becomes the state, at time `time`.
    fn accept(&mut self, state: &mut State, time: Real);

    /// The proposal after accepting `h_try` (the proposal was `h`; `clipped`: `h_try` was cut to land on
    /// the end of the call; `after_rejection`: this step was rejected before).
    fn grow(&self, h: Real, h_try: Real, error: Real, clipped: bool, after_rejection: bool) -> Real;

    /// The proposal after rejecting `h_try`.
    fn shrink(&self, h_try: Real, error: Real) -> Real;

    /// Where the failed trial of `h_try` was not finite, when the step fell below `dt_min` (`finite`: the
    /// error estimate was finite).
    fn non_finite_at(&mut self, system: &dyn System, state: &State, h_try: Real, finite: bool) -> Option<NonFiniteAt>;
}

/// The controller's limits and what it carries between calls.
pub(super) struct AdaptiveController {
    dt_min: Real,
    dt_max: Real,
    first_step: Option<Real>,
    max_rejections: usize,
    max_steps: usize,
    /// Step proposed for the next call; `None` before the first step and after a failure.
    pub next_dt: Option<Real>,
    pub log: Vec<StepLogEntry>,
}

impl AdaptiveController {
    pub fn new(options: &IntegratorOptions) -> Self {
        Self {
            dt_min: options.dt_min,
            dt_max: options.dt_max,
            first_step: options.first_step,
            max_rejections: options.max_rejections,
            max_steps: options.max_steps,
            next_dt: None,
            log: Vec::new(),
        }
    }

    /// Advances `state` by exactly `dt` with `scheme`'s steps; `report` may hold what the scheme did before.
    pub fn run(
        &mut self,
        scheme: &mut impl AdaptiveScheme,
        system: &dyn System,
        state: &mut State,
        dt: Real,
        mut report: StepReport,
    ) -> Result<StepReport, StepError> {
        let t_end = state.time + dt;
        let mut h = match self.next_dt.or(self.first_step) {
            Some(h) => h,
            None => scheme.initial_step(system, state, dt, &mut report),
        }
        .min(self.dt_max);
        let mut steps = 0usize;
        while state.time < t_end {
            steps += 1;
            if steps > self.max_steps {
                self.next_dt = Some(h);
                return Err(StepError::TooManySteps { time: state.time, max_steps: self.max_steps });
            }
            let mut rejections = 0usize;
            let mut after_rejection = false;
            loop {
                // Land exactly on t_end; a clipped step does not shrink the proposal for later steps.
                let remaining = t_end - state.time;
                let clipped = h >= remaining;
                let h_try = if clipped { remaining } else { h };
                if !clipped && (h < self.dt_min || state.time + h_try == state.time) {
                    self.next_dt = None;
                    return Err(StepError::StepTooSmall {
                        time: state.time,
                        dt: h,
                        dt_min: self.dt_min,
                        error_norm: None,
                    });
                }
                let mut error = scheme.try_step(system, state, h_try, &mut report)?;
                let finite = error.is_finite();
                if !finite {
                    error = Real::INFINITY;
                }
                let accepted = scheme.accepts(error);
                if self.log.len() < STEP_LOG_CAPACITY {
                    self.log.push(StepLogEntry { time: state.time, dt: h_try, error, accepted });
                }
                if accepted {
                    h = scheme.grow(h, h_try, error, clipped, after_rejection).min(self.dt_max);
                    scheme.accept(state, if clipped { t_end } else { state.time + h_try });
                    report.last_dt = h_try;
                    break;
                }
                report.steps_rejected += 1;
                rejections += 1;
                after_rejection = true;
                h = scheme.shrink(h_try, error);
                if h < self.dt_min {
                    self.next_dt = None;
                    if let Some(at) = scheme.non_finite_at(system, state, h_try, finite) {
                        return Err(StepError::NonFinite { time: state.time, at, advice: None });
                    }
                    return Err(StepError::StepTooSmall {
                        time: state.time,
                        dt: h,
                        dt_min: self.dt_min,
                        error_norm: Some(error),
                    });
                }
                if rejections >= self.max_rejections {
                    self.next_dt = Some(h);
                    return Err(StepError::TooManyRejections { time: state.time, dt: h, rejections });
                }
            }
        }
        // Each outer iteration ends with one accepted step (a base scheme's own counts do not matter).
        report.steps_accepted = steps as u64;
        self.next_dt = Some(h);
        Ok(report)
    }
}

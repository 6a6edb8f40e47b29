//! Adaptive step doubling, exactly as the lecture (§2): from `u`, compute `u₁` = one step of `Δt` and
//! `u₂` = two steps of `Δt/2` with the base scheme; `e = ‖u₁ − u₂‖∞`. If `e > E_max`, halve `Δt` and
//! retry; otherwise keep `u₂` (the more accurate of the two) and, if `e < E_min`, double `Δt` for the
//! next step. With an explicit Euler base that is three evaluations per step.

use super::{Integrator, IntegratorOptions, StepLogEntry, StepReport, STEP_LOG_CAPACITY};
use crate::error::StepError;
use crate::math::Real;
use crate::state::State;
use crate::system::System;

/// Step doubling around any fixed-step scheme.
pub struct StepDoubling {
    base: Box<dyn Integrator>,
    e_max: Real,
    e_min: Real,
    dt_min: Real,
    dt_max: Real,
    max_rejections: usize,
    max_steps: usize,
    first_step: Option<Real>,
    next_dt: Option<Real>,
    full: State,
    half: State,
    log: Vec<StepLogEntry>,
}

impl StepDoubling {
    pub fn new(base: Box<dyn Integrator>, options: &IntegratorOptions) -> Self {
        let e_min = options.e_min_for(base.order());
        Self {
            base,
            e_max: options.e_max,
            e_min,
            dt_min: options.dt_min,
            dt_max: options.dt_max,
            max_rejections: options.max_rejections,
            max_steps: options.max_steps,
            first_step: options.first_step,
            next_dt: None,
            full: State::default(),
            half: State::default(),
            log: Vec::new(),
        }
    }

    /// `‖u₁ − u₂‖∞` over every position and velocity component; infinite when either is non-finite.
    fn difference(a: &State, b: &State) -> Real {
        let pairs = a.particle_x.iter().zip(&b.particle_x).chain(a.particle_v.iter().zip(&b.particle_v));
        let mut e: Real = 0.0;
        for (p, q) in pairs {
            let d = (*p - *q).abs().max_element();
            if !d.is_finite() {
                return Real::INFINITY;
            }
            e = e.max(d);
        }
        e
    }
}

impl Integrator for StepDoubling {
    fn name(&self) -> &'static str {
        "step_doubling"
    }

    fn order(&self) -> u32 {
        self.base.order()
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        let mut report = StepReport::default();
        let t_end = state.time + dt;
        let mut h = self.next_dt.or(self.first_step).unwrap_or(dt).min(self.dt_max);
        let mut steps = 0usize;
        while state.time < t_end {
            steps += 1;
            if steps > self.max_steps {
                self.next_dt = Some(h);
                return Err(StepError::TooManySteps { time: state.time, max_steps: self.max_steps });
            }
            let mut rejections = 0usize;
            loop {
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
                self.full.assign(state);
                report.merge(&self.base.step(system, &mut self.full, h_try)?);
                self.half.assign(state);
                report.merge(&self.base.step(system, &mut self.half, 0.5 * h_try)?);
                report.merge(&self.base.step(system, &mut self.half, 0.5 * h_try)?);
                let e = Self::difference(&self.full, &self.half);
                let accepted = e <= self.e_max;
                if self.log.len() < STEP_LOG_CAPACITY {
                    self.log.push(StepLogEntry { time: state.time, dt: h_try, error: e, accepted });
                }
                if accepted {
                    self.half.time = if clipped { t_end } else { state.time + h_try };
                    std::mem::swap(state, &mut self.half);
                    if e < self.e_min {
                        h = (2.0 * h_try).max(if clipped { h } else { 0.0 }).min(self.dt_max);
                    } else if !clipped {
                        h = h_try;
                    }
                    report.last_dt = h_try;
                    break;
                }
                report.steps_rejected += 1;
                rejections += 1;
                h = 0.5 * h_try;
                if h < self.dt_min {
                    self.next_dt = None;
                    if let Some(at) = self.half.find_non_finite() {
                        return Err(StepError::NonFinite { time: state.time, at, advice: None });
                    }
                    return Err(StepError::StepTooSmall {
                        time: state.time,
                        dt: h,
                        dt_min: self.dt_min,
                        error_norm: Some(e),
                    });
                }
                if rejections >= self.max_rejections {
                    self.next_dt = Some(h);
                    return Err(StepError::TooManyRejections { time: state.time, dt: h, rejections });
                }
            }
        }
        // The base scheme counted each of its sub-steps as accepted; each outer iteration is one step.
        report.steps_accepted = steps as u64;
        self.next_dt = Some(h);
        Ok(report)
    }

    fn reset(&mut self) {
        self.next_dt = None;
        self.base.reset();
    }

    fn state_changed(&mut self) {
        self.base.state_changed();
    }

    /// `[next_dt or NaN, base checkpoint…]`.
    fn checkpoint(&self) -> Vec<Real> {
        std::iter::once(self.next_dt.unwrap_or(Real::NAN)).chain(self.base.checkpoint()).collect()
    }

    fn restore_checkpoint(&mut self, data: &[Real]) {
        self.next_dt = data.first().copied().filter(|h| !h.is_nan());
        self.base.restore_checkpoint(data.get(1..).unwrap_or(&[]));
    }

    fn step_log(&self) -> &[StepLogEntry] {
        &self.log
    }
}

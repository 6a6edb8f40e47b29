//! Dormand–Prince 5(4) ("ode45"; Dormand & Prince 1980; Hairer, Nørsett & Wanner, *Solving ODEs I*, II.4–5).
//!
//! Seven stages, of which the last is `F` at the new point and is reused as the first stage of the next
//! step (FSAL): six evaluations per step. The fifth-order solution is propagated; the embedded fourth-order
//! one gives the error estimate `err = Δt Σ eᵢ kᵢ`, measured in the weighted RMS norm
//!
//! ```text
//! ‖err‖ = sqrt( 1/N Σ (errⱼ / (atol + rtol · max(|uⱼ|, |u'ⱼ|)))² )
//! ```
//!
//! A step is accepted when `‖err‖ ≤ 1`. The next step is `Δt · min(max_factor, safety · ‖err‖^{−1/5})`
//! after an acceptance (no growth right after a rejection) and `Δt · max(min_factor, safety · ‖err‖^{−1/5})`
//! after a rejection. The first step follows Hairer's selection (II.4, "starting step size").
//!
//! Failures are explicit: a non-finite `F` at an accepted state is reported as such; a trial state whose `F`
//! is non-finite is rejected like a large error, and if that persists down to `dt_min` the report says the
//! right-hand side was non-finite, never "step too small". Every loop is bounded by `max_rejections` and
//! `max_steps`, so a call always returns.

use super::{Integrator, IntegratorOptions, StepLogEntry, StepReport, STEP_LOG_CAPACITY};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{flat, State, StateDot};
use crate::system::System;

const C: [Real; 6] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0];
const A: [&[Real]; 6] = [
    &[],
    &[1.0 / 5.0],
    &[3.0 / 40.0, 9.0 / 40.0],
    &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
    &[19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0],
    &[9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
];
/// Fifth-order weights (the stage-7 row of A, which makes FSAL possible).
const B: [Real; 6] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0];
/// `b − b̂`: fifth minus fourth-order weights, over the seven stages (`E[1] = 0`, skipped in the norm).
const E: [Real; 7] =
    [-71.0 / 57600.0, 0.0, 71.0 / 16695.0, -71.0 / 1920.0, 17253.0 / 339200.0, -22.0 / 525.0, 1.0 / 40.0];

/// The order of the embedded error estimate plus one, for the step-size exponent.
const ERROR_EXPONENT: Real = -1.0 / 5.0;

/// Dormand–Prince 5(4) with step-size control, or fixed steps when `adaptive = false`.
pub struct DormandPrince {
    options: IntegratorOptions,
    k: [StateDot; 7],
    stage: State,
    trial: State,
    /// Step proposed for the next attempt; `None` before the first step.
    next_dt: Option<Real>,
    /// Whether `k[0]` holds `F` at the current state (FSAL).
    first_stage_valid: bool,
    log: Vec<StepLogEntry>,
    /// Scaled error of each unknown, reused between steps.
    error_scratch: Vec<Real>,
}

impl DormandPrince {
    pub fn new(options: IntegratorOptions) -> Self {
        Self {
            options,
            k: Default::default(),
            stage: State::default(),
            trial: State::default(),
            next_dt: None,
            first_stage_valid: false,
            log: Vec::new(),
            error_scratch: Vec::new(),
        }
    }

    /// Hairer's starting step (II.4): `h₀ = 0.01 d₀/d₁`, one explicit Euler probe, then
    /// `h₁ = (0.01 / max(d₁, d₂))^{1/5}` and `h = min(100 h₀, h₁)`. Costs one evaluation.
    fn initial_step(&mut self, system: &dyn System, state: &State, report: &mut StepReport) -> Real {
        let u = state.to_flat();
        let f0 = flat_rate(&self.k[0]);
        let scale: Vec<Real> = u.iter().map(|x| self.options.atol + self.options.rtol * x.abs()).collect();
        let rms = |v: &[Real]| {
            (v.iter().zip(&scale).map(|(x, s)| (x / s).powi(2)).sum::<Real>() / v.len().max(1) as Real).sqrt()
        };
        let (d0, d1) = (rms(&u), rms(&f0));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        self.trial.advance_from(state, h0, &self.k[0]);
        let mut probe = StateDot::zeros(state.particle_count());
        system.eval(&self.trial, &mut probe);
        report.function_evaluations += 1;
        let f1 = flat_rate(&probe);
        let diff: Vec<Real> = f1.iter().zip(&f0).map(|(a, b)| (a - b) / h0).collect();
        let d2 = rms(&diff);
        let h1 = if d1.max(d2) <= 1e-15 { (h0 * 1e-3).max(1e-6) } else { (0.01 / d1.max(d2)).powf(1.0 / 5.0) };
        let h = (100.0 * h0).min(h1);
        if h.is_finite() && h > 0.0 {
            h
        } else {
            h0
        }
    }

    /// Evaluates `k₀ = F(state)` unless the last step left it (FSAL).
    fn ensure_first_stage(&mut self, system: &dyn System, state: &State, report: &mut StepReport) {
        if !self.first_stage_valid || self.k[0].particle_dx.len() != state.particle_count() {
            self.k[0].reset(state.particle_count());
            system.eval(state, &mut self.k[0]);
            report.function_evaluations += 1;
            self.first_stage_valid = true;
        }
    }

    /// One Dormand–Prince step of size `h` from `state` into `self.trial`; `k[0]` must hold `F(state)`.
    /// A non-finite stage propagates into the trial state and so into the error norm, which the caller
    /// checks: no per-stage scan is needed.
    fn try_step(&mut self, system: &dyn System, state: &State, h: Real) {
        let n = state.particle_count();
        for s in 1..7 {
            let (done, rest) = self.k.split_at_mut(s);
            let target = if s < 6 { &mut self.stage } else { &mut self.trial };
            target.advance_from_sum(state, h, A.get(s).copied().unwrap_or(&B), done);
            target.time = state.time + C.get(s).map_or(h, |c| c * h);
            rest[0].reset(n);
            system.eval(target, &mut rest[0]);
        }
    }

    /// `‖Δt Σ eᵢ kᵢ‖` in the weighted RMS norm with scale `atol + rtol · max(|u|, |u'|)`: one pass that
    /// writes the scaled errors (vectorises: no reduction), then eight fixed partial sums added in order.
    fn error_norm(&mut self, h: Real, state: &State) -> Real {
        let (atol, rtol) = (self.options.atol, self.options.rtol);
        let mut sum = 0.0;
        let mut count = 0usize;
        for block in 0..2 {
            fn pick(s: &State, block: usize) -> &[Real] {
                flat(if block == 0 { &s.particle_x } else { &s.particle_v })
            }
            let (u, u_new) = (pick(state, block), pick(&self.trial, block));
            let len = u.len();
            let u_new = &u_new[..len];
            let k: [&[Real]; 7] = std::array::from_fn(|s| {
                &flat(if block == 0 { &self.k[s].particle_dx } else { &self.k[s].particle_dv })[..len]
            });
            let [k0, _, k2, k3, k4, k5, k6] = k;
            self.error_scratch.resize(len, 0.0);
            let ratio = &mut self.error_scratch[..len];
            for j in 0..len {
                let e = h * (E[0] * k0[j] + E[2] * k2[j] + E[3] * k3[j] + E[4] * k4[j] + E[5] * k5[j] + E[6] * k6[j]);
                ratio[j] = e / (atol + rtol * u[j].abs().max(u_new[j].abs()));
            }
            let mut partial = [0.0; 8];
            let chunks = ratio.chunks_exact(8);
            let rest = chunks.remainder();
            for chunk in chunks {
                for (acc, r) in partial.iter_mut().zip(chunk) {
                    *acc += r * r;
                }
            }
            for (acc, r) in partial.iter_mut().zip(rest) {
                *acc += r * r;
            }
            sum += partial.iter().sum::<Real>();
            count += len;
        }
        (sum / count.max(1) as Real).sqrt()
    }

    fn fixed_step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        let mut report = StepReport::default();
        self.ensure_first_stage(system, state, &mut report);
        self.try_step(system, state, dt);
        report.function_evaluations += 6;
        std::mem::swap(state, &mut self.trial);
        self.k.swap(0, 6);
        report.steps_accepted = 1;
        report.last_dt = dt;
        Ok(report)
    }
}

fn flat_rate(rate: &StateDot) -> Vec<Real> {
    flat(&rate.particle_dx).iter().chain(flat(&rate.particle_dv)).copied().collect()
}

impl Integrator for DormandPrince {
    fn name(&self) -> &'static str {
        "rk45"
    }

    fn order(&self) -> u32 {
        5
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        if !self.options.adaptive {
            return self.fixed_step(system, state, dt);
        }
        let o = self.options.clone();
        let mut report = StepReport::default();
        let t_end = state.time + dt;
        self.ensure_first_stage(system, state, &mut report);
        if let Some(at) = self.k[0].find_non_finite() {
            self.first_stage_valid = false;
            return Err(StepError::NonFinite { time: state.time, at, advice: None });
        }
        let mut h = match (self.next_dt, o.first_step) {
            (Some(h), _) => h,
            (None, Some(h)) => h,
            (None, None) => self.initial_step(system, state, &mut report),
        }
        .min(o.dt_max);
        let mut steps = 0usize;
        while state.time < t_end {
            steps += 1;
            if steps > o.max_steps {
                self.next_dt = Some(h);
                return Err(StepError::TooManySteps { time: state.time, max_steps: o.max_steps });
            }
            let mut rejections = 0usize;
            let mut rejected_since_accept = false;
            loop {
                // Land exactly on t_end; a clipped step does not shrink the proposal for later steps.
                let remaining = t_end - state.time;
                let clipped = h >= remaining;
                let h_try = if clipped { remaining } else { h };
                if !clipped && (h < o.dt_min || state.time + h_try == state.time) {
                    self.next_dt = None;
                    return Err(StepError::StepTooSmall {
                        time: state.time,
                        dt: h,
                        dt_min: o.dt_min,
                        error_norm: None,
                    });
                }
                self.try_step(system, state, h_try);
                report.function_evaluations += 6;
                let mut error = self.error_norm(h_try, state);
                let finite = error.is_finite();
                if !finite {
                    error = Real::INFINITY;
                }
                let accepted = error <= 1.0;
                if self.log.len() < STEP_LOG_CAPACITY {
                    self.log.push(StepLogEntry { time: state.time, dt: h_try, error, accepted });
                }
                if accepted {
                    let mut factor = if error == 0.0 {
                        o.max_factor
                    } else {
                        o.max_factor.min(o.safety * error.powf(ERROR_EXPONENT))
                    };
                    if rejected_since_accept {
                        factor = factor.min(1.0);
                    }
                    h = if clipped { (h_try * factor).max(h.min(o.dt_max)) } else { h_try * factor };
                    h = h.min(o.dt_max);
                    if clipped {
                        self.trial.time = t_end;
                    }
                    std::mem::swap(state, &mut self.trial);
                    self.k.swap(0, 6);
                    report.steps_accepted += 1;
                    report.last_dt = h_try;
                    break;
                }
                report.steps_rejected += 1;
                rejections += 1;
                rejected_since_accept = true;
                let shrink =
                    if error.is_finite() { o.min_factor.max(o.safety * error.powf(ERROR_EXPONENT)) } else { 0.25 };
                h = h_try * shrink;
                if h < o.dt_min {
                    self.next_dt = None;
                    if !finite {
                        let mut probe = StateDot::zeros(state.particle_count());
                        self.stage.advance_from(state, h_try, &self.k[0]);
                        system.eval(&self.stage, &mut probe);
                        let at = probe
                            .find_non_finite()
                            .unwrap_or(crate::state::NonFiniteAt { particle: 0, quantity: "acceleration" });
                        return Err(StepError::NonFinite { time: state.time, at, advice: None });
                    }
                    return Err(StepError::StepTooSmall {
                        time: state.time,
                        dt: h,
                        dt_min: o.dt_min,
                        error_norm: Some(error),
                    });
                }
                if rejections >= o.max_rejections {
                    self.next_dt = Some(h);
                    return Err(StepError::TooManyRejections { time: state.time, dt: h, rejections });
                }
            }
        }
        self.next_dt = Some(h);
        Ok(report)
    }

    fn reset(&mut self) {
        self.next_dt = None;
        self.first_stage_valid = false;
    }

    fn state_changed(&mut self) {
        self.first_stage_valid = false;
    }

    fn checkpoint(&self) -> Vec<Real> {
        self.next_dt.into_iter().collect()
    }

    fn restore_checkpoint(&mut self, data: &[Real]) {
        self.next_dt = data.first().copied();
        self.first_stage_valid = false;
    }

    fn step_log(&self) -> &[StepLogEntry] {
        &self.log
    }
}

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
//! right-hand side was non-finite, never "step too small". The loop over steps is the shared
//! [`AdaptiveController`].

use super::adaptive::{AdaptiveController, AdaptiveScheme};
use super::{Integrator, IntegratorOptions, StepLogEntry, StepReport};
use crate::error::StepError;
use crate::math::Real;
use crate::state::{NonFiniteAt, State, StateDot, PARTS};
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
    controller: AdaptiveController,
    stages: Stages,
}

/// The stages, trial state and step-size rule of one Dormand–Prince step.
struct Stages {
    options: IntegratorOptions,
    k: [StateDot; 7],
    stage: State,
    trial: State,
    /// Whether `k[0]` holds `F` at the current state (FSAL).
    first_stage_valid: bool,
    /// Scaled error of each unknown, reused between steps.
    error_scratch: Vec<Real>,
}

impl DormandPrince {
    pub fn new(options: IntegratorOptions) -> Self {
        Self {
            controller: AdaptiveController::new(&options),
            stages: Stages {
                options,
                k: Default::default(),
                stage: State::default(),
                trial: State::default(),
                first_stage_valid: false,
                error_scratch: Vec::new(),
            },
        }
    }
}

impl Stages {
    /// Evaluates `k₀ = F(state)` unless the last step left it (FSAL).
    fn ensure_first_stage(&mut self, system: &dyn System, state: &State, report: &mut StepReport) {
        if !self.first_stage_valid
            || self.k[0].particle_count() != state.particle_count()
            || self.k[0].body_count() != state.body_count()
        {
            self.k[0].reset(state);
            system.eval(state, &mut self.k[0]);
            report.function_evaluations += 1;
            self.first_stage_valid = true;
        }
    }

    /// One Dormand–Prince step of size `h` from `state` into `self.trial`; `k[0]` must hold `F(state)`.
    /// A non-finite stage propagates into the trial state and so into the error norm, which the caller
    /// checks: no per-stage scan is needed.
    fn stages(&mut self, system: &dyn System, state: &State, h: Real) {
        for s in 1..7 {
            let (done, rest) = self.k.split_at_mut(s);
            let target = if s < 6 { &mut self.stage } else { &mut self.trial };
            target.stage(state, h, C.get(s).copied().unwrap_or(1.0), A.get(s).copied().unwrap_or(&B), done);
            rest[0].reset(state);
            system.eval(target, &mut rest[0]);
        }
    }

    /// `‖Δt Σ eᵢ kᵢ‖` in the weighted RMS norm with scale `atol + rtol · max(|u|, |u'|)`: one pass per part
    /// of the state that writes the scaled errors (vectorises: no reduction), then eight fixed partial sums
    /// added in order.
    fn error_norm(&mut self, h: Real, state: &State) -> Real {
        let (atol, rtol) = (self.options.atol, self.options.rtol);
        let mut sum = 0.0;
        let mut count = 0usize;
        let (u_parts, u_new_parts) = (state.parts(), self.trial.parts());
        let k_parts: [[&[Real]; PARTS]; 7] = std::array::from_fn(|s| self.k[s].parts());
        for part in 0..PARTS {
            let (u, u_new) = (u_parts[part], u_new_parts[part]);
            let len = u.len();
            let u_new = &u_new[..len];
            let k: [&[Real]; 7] = std::array::from_fn(|s| &k_parts[s][part][..len]);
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
        self.stages(system, state, dt);
        report.function_evaluations += 6;
        std::mem::swap(state, &mut self.trial);
        self.k.swap(0, 6);
        report.steps_accepted = 1;
        report.last_dt = dt;
        Ok(report)
    }
}

impl AdaptiveScheme for Stages {
    /// Hairer's starting step (II.4): `h₀ = 0.01 d₀/d₁`, one explicit Euler probe, then
    /// `h₁ = (0.01 / max(d₁, d₂))^{1/5}` and `h = min(100 h₀, h₁)`. Costs one evaluation.
    fn initial_step(&mut self, system: &dyn System, state: &State, _dt: Real, report: &mut StepReport) -> Real {
        let u = state.to_flat();
        let f0 = self.k[0].to_flat();
        let scale: Vec<Real> = u.iter().map(|x| self.options.atol + self.options.rtol * x.abs()).collect();
        let rms = |v: &[Real]| {
            (v.iter().zip(&scale).map(|(x, s)| (x / s).powi(2)).sum::<Real>() / v.len().max(1) as Real).sqrt()
        };
        let (d0, d1) = (rms(&u), rms(&f0));
        let h0 = if d0 < 1e-5 || d1 < 1e-5 { 1e-6 } else { 0.01 * d0 / d1 };
        self.trial.advance_from(state, h0, &self.k[0]);
        let mut probe = StateDot::zeros_like(state);
        system.eval(&self.trial, &mut probe);
        report.function_evaluations += 1;
        let f1 = probe.to_flat();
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

    fn try_step(
        &mut self,
        system: &dyn System,
        state: &State,
        h: Real,
        report: &mut StepReport,
    ) -> Result<Real, StepError> {
        self.stages(system, state, h);
        report.function_evaluations += 6;
        Ok(self.error_norm(h, state))
    }

    fn accepts(&self, error: Real) -> bool {
        error <= 1.0
    }

    fn accept(&mut self, state: &mut State, time: Real) {
        self.trial.time = time;
        std::mem::swap(state, &mut self.trial);
        self.k.swap(0, 6);
    }

    /// `h_try · min(max_factor, safety · ‖err‖^{−1/5})`, no growth right after a rejection; a clipped step
    /// keeps the larger of that and the proposal it was cut from.
    fn grow(&self, h: Real, h_try: Real, error: Real, clipped: bool, after_rejection: bool) -> Real {
        let o = &self.options;
        let mut factor =
            if error == 0.0 { o.max_factor } else { o.max_factor.min(o.safety * error.powf(ERROR_EXPONENT)) };
        if after_rejection {
            factor = factor.min(1.0);
        }
        if clipped {
            (h_try * factor).max(h.min(o.dt_max))
        } else {
            h_try * factor
        }
    }

    /// `h_try · max(min_factor, safety · ‖err‖^{−1/5})`, a quarter after a non-finite trial.
    fn shrink(&self, h_try: Real, error: Real) -> Real {
        let o = &self.options;
        h_try * if error.is_finite() { o.min_factor.max(o.safety * error.powf(ERROR_EXPONENT)) } else { 0.25 }
    }

    /// A non-finite trial is reported by where `F` is non-finite after an Euler step of `h_try`.
    fn non_finite_at(&mut self, system: &dyn System, state: &State, h_try: Real, finite: bool) -> Option<NonFiniteAt> {
        if finite {
            return None;
        }
        let mut probe = StateDot::zeros_like(state);
        self.stage.advance_from(state, h_try, &self.k[0]);
        system.eval(&self.stage, &mut probe);
        Some(probe.find_non_finite().unwrap_or(NonFiniteAt::point(0, "acceleration")))
    }
}

impl Integrator for DormandPrince {
    fn name(&self) -> &'static str {
        "rk45"
    }

    fn order(&self) -> u32 {
        5
    }

    fn step(&mut self, system: &dyn System, state: &mut State, dt: Real) -> Result<StepReport, StepError> {
        if !self.stages.options.adaptive {
            return self.stages.fixed_step(system, state, dt);
        }
        let mut report = StepReport::default();
        self.stages.ensure_first_stage(system, state, &mut report);
        if let Some(at) = self.stages.k[0].find_non_finite() {
            self.stages.first_stage_valid = false;
            return Err(StepError::NonFinite { time: state.time, at, advice: None });
        }
        self.controller.run(&mut self.stages, system, state, dt, report)
    }

    fn reset(&mut self) {
        self.controller.next_dt = None;
        self.stages.first_stage_valid = false;
    }

    fn state_changed(&mut self) {
        self.stages.first_stage_valid = false;
    }

    fn checkpoint(&self) -> Vec<Real> {
        self.controller.next_dt.into_iter().collect()
    }

    fn restore_checkpoint(&mut self, data: &[Real]) {
        self.controller.next_dt = data.first().copied();
        self.stages.first_stage_valid = false;
    }

    fn step_log(&self) -> &[StepLogEntry] {
        &self.controller.log
    }
}

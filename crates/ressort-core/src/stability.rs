//! Stability advice: the largest stable step of each explicit scheme, from the system's stiffness.
//!
//! For `M ẍ = f`, near a state the motion is governed by `M⁻¹K` (`K = −∂f/∂x`) and `M⁻¹D`. Gershgorin's
//! theorem bounds the largest eigenvalue from above, `ω²_max ≤ maxᵢ Σⱼ |(M⁻¹K)ᵢⱼ|` over scalar rows, and
//! power iteration on `M^{-1/2} K M^{-1/2}` estimates it from below; the advice uses the estimate with a
//! margin, capped by the bound, so a predicted step is neither unsafe nor needlessly small. On the test equation `x'' = −ω² x` each scheme is stable
//! while `ωΔt` stays inside its stability interval on the imaginary axis:
//!
//! | scheme           | undamped limit      | notes                                              |
//! |------------------|---------------------|----------------------------------------------------|
//! | symplectic_euler | `Δt < 2/ω`          | leapfrog-equivalent                                |
//! | rk4              | `Δt < 2√2/ω`        | `|R(iz)| ≤ 1` for `|z| ≤ 2√2`                      |
//! | explicit_euler   | none                | needs damping: `Δt < μ/k` for a damped spring     |
//! | midpoint         | none                | `|R(iz)|² = 1 + z⁴/4`; grows slowly                |
//! | implicit_euler   | unconditional       | linearised: very stable in practice               |

use crate::force_model::JacobianMode;
use crate::integrate::IntegratorKind;
use crate::math::{DVec3, Real};
use crate::state::State;
use crate::system::Mechanical;

/// Stiffness and damping bounds of a mechanical system at a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityAdvice {
    /// The highest angular frequency used for advice [rad/s]: the power-iteration estimate with a 12%
    /// margin, never above the Gershgorin bound.
    pub omega_max: Real,
    /// Gershgorin upper bound of the highest angular frequency [rad/s] (never below the true one).
    pub omega_bound: Real,
    /// Power-iteration estimate of the highest angular frequency [rad/s] (never above the true one).
    pub omega_estimate: Real,
    /// Upper bound of the largest damping rate `λ_max(M⁻¹D)` [1/s].
    pub damping_rate_max: Real,
}

/// Power iterations for the estimate: enough for the spring networks and cloths of a scene check.
const POWER_ITERATIONS: usize = 200;

/// The estimate's margin on ω² (so ω gets √1.25 ≈ 1.12): power iteration approaches the largest
/// eigenvalue from below, and stretched springs stiffen as a run goes on.
const ESTIMATE_MARGIN: Real = 1.25;

impl StabilityAdvice {
    /// Bounds for `system` at `state`, on the free degrees of freedom (pinned points do not move).
    pub fn of(system: &dyn Mechanical, state: &State) -> Self {
        let mut jac = system.new_jacobian(JacobianMode::Definite);
        system.assemble_jacobian(state, &mut jac);
        let masses = system.masses();
        let pattern = system.pattern().clone();
        let free = |i: usize| !system.is_pinned(i);
        // Gershgorin: λ_max(M⁻¹K) ≤ maxᵢ Σⱼ |(M⁻¹K)ᵢⱼ| over the scalar rows and columns of free points.
        let row_bound = |m: &ressort_sparse::BlockMatrix| {
            let mut bound: Real = 0.0;
            for i in (0..pattern.row_count()).filter(|&i| free(i)) {
                for r in 0..3 {
                    let sum: Real = pattern
                        .row_slots(i)
                        .filter(|&s| free(pattern.column_of(s)))
                        .map(|s| (0..3).map(|c| m.at(s).col(c)[r].abs()).sum::<Real>())
                        .sum();
                    bound = bound.max(sum / masses[i]);
                }
            }
            bound
        };
        let lambda_bound = row_bound(&jac.stiffness);
        // Power iteration on the symmetric A = M^{-1/2} K M^{-1/2} restricted to the free points, from a fixed
        // start vector (deterministic); the Rayleigh quotient xᵀAx / xᵀx estimates λ_max from below.
        let n = pattern.row_count();
        let scale: Vec<Real> = (0..n).map(|i| if free(i) { 1.0 / masses[i].sqrt() } else { 0.0 }).collect();
        let mut x: Vec<DVec3> = (0..n)
            .map(|i| {
                let h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
                let s = |k: u64| ((h >> k) & 0xFF) as Real / 255.0 - 0.5;
                DVec3::new(s(0), s(8), s(16)) * scale[i]
            })
            .collect();
        let mut y = vec![DVec3::ZERO; n];
        let mut lambda_estimate: Real = 0.0;
        for _ in 0..POWER_ITERATIONS {
            let norm = x.iter().map(|v| v.length_squared()).sum::<Real>().sqrt();
            if norm == 0.0 || !norm.is_finite() {
                break;
            }
            x.iter_mut().for_each(|v| *v /= norm);
            let scaled: Vec<DVec3> = x.iter().zip(&scale).map(|(v, s)| *v * *s).collect();
            ressort_sparse::LinearOperator::apply(&jac.stiffness, &scaled, &mut y);
            for (yi, s) in y.iter_mut().zip(&scale) {
                *yi *= *s;
            }
            lambda_estimate = x.iter().zip(&y).map(|(a, b)| a.dot(*b)).sum::<Real>().max(0.0);
            std::mem::swap(&mut x, &mut y);
        }
        let lambda = (ESTIMATE_MARGIN * lambda_estimate).min(lambda_bound);
        Self {
            omega_max: lambda.sqrt(),
            omega_bound: lambda_bound.sqrt(),
            omega_estimate: lambda_estimate.sqrt(),
            damping_rate_max: row_bound(&jac.damping),
        }
    }

    /// Largest stable step for a fixed-step explicit scheme, when one exists.
    ///
    /// Symplectic Euler on `x'' = −ω² x − d x'` has the amplification matrix `[[1 − h d − h²ω², h],
    /// [−hω², 1]]` in `(v, x)` form, stable while `h d < 2` and `ω² h² < 4 − 2 h d`, that is
    /// `h < min(2/d, (√(d² + 4ω²) − d) / ω²)` (`2/ω` without damping). The bounds `ω_max` and the largest
    /// damping rate `d` are taken together, the safe side. RK4 uses its undamped limit `2√2/ω`, which damping
    /// only widens.
    pub fn max_stable_dt(&self, kind: IntegratorKind) -> Option<Real> {
        if self.omega_max <= 0.0 {
            return None;
        }
        let (w, d) = (self.omega_max, self.damping_rate_max);
        match kind {
            IntegratorKind::SymplecticEuler => {
                let oscillation = ((d * d + 4.0 * w * w).sqrt() - d) / (w * w);
                Some(if d > 0.0 { oscillation.min(2.0 / d) } else { oscillation })
            }
            IntegratorKind::Rk4 => Some(2.0 * std::f64::consts::SQRT_2 / w),
            _ => None,
        }
    }

    /// The warning to give before a run of `kind` at step `dt` starts, when the advisor expects it to blow up:
    /// a fixed explicit step beyond the scheme's stable step (symplectic Euler, RK4), or a scheme with none
    /// for undamped oscillation (explicit Euler, midpoint) on a stiff system.
    pub fn warning(&self, kind: IntegratorKind, dt: Real) -> Option<String> {
        if self.omega_max <= 0.0 {
            return None;
        }
        let unstable = match self.max_stable_dt(kind) {
            Some(limit) => dt > limit,
            None => matches!(kind, IntegratorKind::ExplicitEuler | IntegratorKind::Midpoint),
        };
        unstable.then(|| format!("stability: {}", self.advise(kind, dt)))
    }

    /// A sentence suggesting what would work for `kind` at step `dt`.
    pub fn advise(&self, kind: IntegratorKind, dt: Real) -> String {
        if self.omega_max <= 0.0 {
            return format!("the system has no stiffness; try a smaller step than dt = {dt} s");
        }
        let symplectic = 0.9 * self.max_stable_dt(IntegratorKind::SymplecticEuler).unwrap_or(0.0);
        match kind {
            IntegratorKind::SymplecticEuler | IntegratorKind::Rk4 => {
                let limit = self.max_stable_dt(kind).expect("defined for these schemes");
                let safe = 0.9 * limit;
                if dt > limit {
                    let substeps = (dt / safe).ceil();
                    format!(
                        "{kind} is stable for dt < {limit:.3e} s here (highest frequency ≈ {:.3e} rad/s): use \
                         dt ≤ {safe:.3e} s ({substeps} substeps per step of the current dt = {dt} s) or implicit_euler",
                        self.omega_max
                    )
                } else {
                    format!(
                        "dt = {dt} s is below {kind}'s estimated limit {limit:.3e} s at this state, so the blow-up \
                         comes from stiffening springs or contacts: halve the step (dt ≤ {:.3e} s) or use implicit_euler",
                        dt / 2.0
                    )
                }
            }
            IntegratorKind::ImplicitEuler => format!(
                "the linearised implicit step failed to hold at dt = {dt} s; take smaller steps (e.g. dt ≤ {:.3e} s)",
                dt / 4.0
            ),
            IntegratorKind::Rk45 | IntegratorKind::StepDoubling => format!(
                "the system is stiff (highest frequency ≤ {:.3e} rad/s): tighten the tolerances, or use implicit_euler",
                self.omega_max
            ),
            IntegratorKind::ExplicitEuler | IntegratorKind::Midpoint => format!(
                "{kind} has no stable step for undamped oscillation (highest frequency ≤ {:.3e} rad/s): use \
                 symplectic_euler with dt ≤ {symplectic:.3e} s, rk4 with dt ≤ {:.3e} s, or implicit_euler",
                self.omega_max,
                0.9 * 2.0 * std::f64::consts::SQRT_2 / self.omega_max
            ),
        }
    }
}

//! Stability advice: the largest stable step of each explicit scheme, from the system's stiffness.
//!
//! For `M ẍ = f`, near a state the motion is governed by `M⁻¹K` (`K = −∂f/∂x`) and `M⁻¹D`. Gershgorin's
//! theorem bounds the largest eigenvalue: `ω²_max ≤ maxᵢ Σⱼ |(M⁻¹K)ᵢⱼ|` over scalar rows, so the steps
//! derived from this bound are on the safe side. On the test equation `x'' = −ω² x` each scheme is stable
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
use crate::math::Real;
use crate::mechanical_system::MechanicalSystem;
use crate::state::State;

/// Stiffness and damping bounds of a mechanical system at a state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityAdvice {
    /// Upper bound of the highest angular frequency [rad/s].
    pub omega_max: Real,
    /// Upper bound of the largest damping rate `λ_max(M⁻¹D)` [1/s].
    pub damping_rate_max: Real,
}

impl StabilityAdvice {
    /// Bounds for `system` at `state` (free points only: pinned rows do not move).
    pub fn of(system: &MechanicalSystem, state: &State) -> Self {
        let mut jac = system.new_jacobian(JacobianMode::Definite);
        system.assemble_jacobian(state, &mut jac);
        let masses = crate::system::System::particle_mass(system).expect("mechanical systems have masses");
        let pattern = system.pattern().clone();
        let row_bound = |m: &ressort_sparse::BlockMatrix| {
            let mut bound: Real = 0.0;
            for i in (0..pattern.row_count()).filter(|&i| !system.is_pinned(i)) {
                for r in 0..3 {
                    let sum: Real =
                        pattern.row_slots(i).map(|s| (0..3).map(|c| m.at(s).col(c)[r].abs()).sum::<Real>()).sum();
                    bound = bound.max(sum / masses[i]);
                }
            }
            bound
        };
        Self { omega_max: row_bound(&jac.stiffness).sqrt(), damping_rate_max: row_bound(&jac.damping) }
    }

    /// Largest stable step for a fixed-step explicit scheme, when one exists for undamped motion.
    pub fn max_stable_dt(&self, kind: IntegratorKind) -> Option<Real> {
        if self.omega_max <= 0.0 {
            return None;
        }
        match kind {
            IntegratorKind::SymplecticEuler => Some(2.0 / self.omega_max),
            IntegratorKind::Rk4 => Some(2.0 * std::f64::consts::SQRT_2 / self.omega_max),
            _ => None,
        }
    }

    /// A sentence suggesting what would work for `kind` at step `dt`.
    pub fn advise(&self, kind: IntegratorKind, dt: Real) -> String {
        if self.omega_max <= 0.0 {
            return format!("the system has no stiffness; try a smaller step than dt = {dt} s");
        }
        let symplectic = 0.9 * 2.0 / self.omega_max;
        match kind {
            IntegratorKind::SymplecticEuler | IntegratorKind::Rk4 => {
                let limit = self.max_stable_dt(kind).expect("defined for these schemes") * 0.9;
                let substeps = (dt / limit).ceil().max(1.0);
                format!(
                    "{kind} is stable for dt < {:.3e} s here (highest frequency ≤ {:.3e} rad/s): use dt ≤ {limit:.3e} s \
                     ({substeps} substeps of the current dt = {dt} s) or implicit_euler",
                    limit / 0.9,
                    self.omega_max
                )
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

//! The implicit rotation steps of a rigid body, in the body frame of the step's start.
//!
//! With the angular momentum `L` held over the step (the torque has been applied as a kick), the body turns
//! by the Cayley rotation `C(hω) = (I − hω̂/2)⁻¹ (I + hω̂/2)`, the rotation by `2 atan(h|ω|/2)` about `ω`, whose
//! quaternion is `(1, hω/2)` normalised; its body-frame momentum goes from `L₀` to `L₁ = C(hω)ᵀ L₀`. The
//! angular velocity of the step solves
//!
//! ```text
//! midpoint      I ω = (L₀ + C(hω)ᵀ L₀) / 2      L₁ − L₀ = −h ω × (L₀ + L₁)/2: the implicit midpoint rule on
//!                                               Euler's equations L̇ = L × ω, exact for |L| and for the
//!                                               energy ½ L·I⁻¹L (their change is h (ω × L_mid)·ω = 0)
//! backward      I ω = C(hω)ᵀ L₀                 ω the angular velocity at the step's end (backward Euler)
//! ```
//! The midpoint form is symplectic Euler's rotation: the implicit treatment of the gyroscopic term that keeps
//! a spinning body from gaining energy (Catto, "Numerical methods", GDC 2015, takes one Newton iteration of
//! the backward form; solved to round-off here, the midpoint form conserves energy exactly). Both are
//! solved by Newton's method on the 3×3 residual, its Jacobian by central differences.

use crate::math::{DMat3, DQuat, DVec3, Real};

/// Which implicit rotation to solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RotationRule {
    /// `I ω = (L₀ + L₁)/2`: energy and |L| conserved.
    Midpoint,
    /// `I ω = L₁`: backward Euler.
    Backward,
}

/// Most Newton iterations of a rotation solve (it converges quadratically from `I⁻¹ L₀`).
const ITERATIONS: usize = 30;

/// The unit quaternion of the Cayley rotation `C(θ)`: `(1, θ/2)` normalised.
pub fn cayley(theta: DVec3) -> DQuat {
    let half = 0.5 * theta;
    DQuat::from_xyzw(half.x, half.y, half.z, 1.0).normalize()
}

fn residual(inertia: DVec3, l0: DVec3, h: Real, rule: RotationRule, omega: DVec3) -> DVec3 {
    let l1 = cayley(h * omega).inverse() * l0;
    let target = match rule {
        RotationRule::Midpoint => 0.5 * (l0 + l1),
        RotationRule::Backward => l1,
    };
    inertia * omega - target
}

/// The angular velocity of the step (body frame of its start) for principal moments `inertia` and body-frame
/// momentum `l0`, by the `rule`; the body's turn is then `q₁ = q₀ ⊗ cayley(h ω)`.
pub fn solve_rotation(inertia: DVec3, l0: DVec3, h: Real, rule: RotationRule) -> DVec3 {
    let mut omega = l0 / inertia;
    let scale = l0.length().max(Real::MIN_POSITIVE);
    for _ in 0..ITERATIONS {
        let r = residual(inertia, l0, h, rule, omega);
        if r.length() <= 4.0 * Real::EPSILON * scale {
            break;
        }
        let delta = 1e-6 * (omega.length() + scale / inertia.max_element());
        let column = |axis: DVec3| {
            let plus = residual(inertia, l0, h, rule, omega + delta * axis);
            let minus = residual(inertia, l0, h, rule, omega - delta * axis);
            (plus - minus) / (2.0 * delta)
        };
        let jacobian = DMat3::from_cols(column(DVec3::X), column(DVec3::Y), column(DVec3::Z));
        let step = jacobian.inverse() * r;
        if !step.is_finite() {
            break;
        }
        omega -= step;
    }
    omega
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cayley_turns_by_twice_the_arctangent_of_half_the_angle() {
        let theta = DVec3::new(0.3, -0.2, 0.9);
        let (axis, angle) = cayley(theta).to_axis_angle();
        assert!((angle - 2.0 * (0.5 * theta.length()).atan()).abs() < 1e-14);
        assert!((axis - theta.normalize()).length() < 1e-14);
    }

    #[test]
    fn midpoint_rotation_conserves_energy_and_momentum_magnitude() {
        let inertia = DVec3::new(1.0, 2.0, 3.0);
        let l0 = DVec3::new(0.4, 5.0, 0.3);
        let h = 0.05;
        let omega = solve_rotation(inertia, l0, h, RotationRule::Midpoint);
        let l1 = cayley(h * omega).inverse() * l0;
        let energy = |l: DVec3| 0.5 * l.dot(l / inertia);
        assert!((energy(l1) - energy(l0)).abs() < 1e-13 * energy(l0));
        assert!((l1.length() - l0.length()).abs() < 1e-13 * l0.length());
        assert!(residual(inertia, l0, h, RotationRule::Midpoint, omega).length() < 1e-13);
    }

    #[test]
    fn backward_rotation_solves_for_the_end_velocity() {
        let inertia = DVec3::new(1.0, 2.0, 3.0);
        let l0 = DVec3::new(0.4, 5.0, 0.3);
        let omega = solve_rotation(inertia, l0, 0.1, RotationRule::Backward);
        let l1 = cayley(0.1 * omega).inverse() * l0;
        assert!((inertia * omega - l1).length() < 1e-13);
    }
}
